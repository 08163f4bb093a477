#include "dempnm/pnm/invasion.hpp"

#include "dempnm/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <string>

namespace dempnm::pnm {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// Union–find with path halving and an outlet flag per root.
struct OutletUnionFind {
    std::vector<Index> parent;
    std::vector<std::uint8_t> outlet;
    explicit OutletUnionFind(std::size_t n) : parent(n, -1), outlet(n, 0) {}
    bool present(Index x) const { return parent[x] >= 0; }
    void add(Index x, bool is_outlet) {
        parent[x] = x;
        outlet[x] = is_outlet ? 1 : 0;
    }
    Index find(Index x) {
        while (parent[x] != x) {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        return x;
    }
    void join(Index a, Index b) {
        a = find(a);
        b = find(b);
        if (a == b)
            return;
        if (a > b)
            std::swap(a, b); // deterministic root
        parent[b] = a;
        outlet[a] = outlet[a] | outlet[b];
    }
};

} // namespace

const char* to_string(PoreState s) {
    switch (s) {
    case PoreState::water:
        return "water";
    case PoreState::trapped_water:
        return "trapped_water";
    case PoreState::air:
        return "air";
    case PoreState::trapped_air:
        return "trapped_air";
    }
    return "?";
}

bool Invasion::Later::operator()(const Candidate& a, const Candidate& b) const {
    if (a.key != b.key)
        return a.key > b.key;
    if (a.pore != b.pore)
        return a.pore > b.pore;
    return a.throat > b.throat;
}

Invasion::Invasion(InvasionNetwork network, bool trapping, TrappingAlgorithm algorithm)
    : net_(std::move(network)), trapping_(trapping), algorithm_(algorithm) {
    const std::size_t np = net_.pore_count;
    const std::size_t nt = net_.throat_pores.size();
    const auto check = [&](std::size_t got, std::size_t want, const char* what, bool optional) {
        if (got != want && !(optional && got == 0))
            throw InputError(std::string("invasion: ") + what + " has " + std::to_string(got) +
                             " entries, expected " + std::to_string(want));
    };
    check(net_.throat_entry_pressure.size(), nt, "throat_entry_pressure", false);
    check(net_.pore_drainage_pressure.size(), np, "pore_drainage_pressure", true);
    check(net_.pore_imbibition_pressure.size(), np, "pore_imbibition_pressure", true);
    check(net_.air_reservoir.size(), np, "air_reservoir", false);
    check(net_.air_reservoir_entry_pressure.size(), np, "air_reservoir_entry_pressure", true);
    check(net_.water_reservoir.size(), np, "water_reservoir", false);
    for (const auto& tp : net_.throat_pores)
        for (Index p : tp)
            if (p < 0 || static_cast<std::size_t>(p) >= np)
                throw InputError("invasion: throat joins pore " + std::to_string(p) +
                                 ", expected 0.." + std::to_string(np - 1));
    if (std::count(net_.air_reservoir.begin(), net_.air_reservoir.end(), 1) == 0)
        throw InputError("invasion: no pore is open to the air reservoir");
    // A pore on both boundaries belongs to the air reservoir.
    for (std::size_t p = 0; p < np; ++p)
        if (net_.air_reservoir[p])
            net_.water_reservoir[p] = 0;

    adj_offsets_.assign(np + 1, 0);
    for (const auto& tp : net_.throat_pores) {
        ++adj_offsets_[tp[0] + 1];
        ++adj_offsets_[tp[1] + 1];
    }
    std::partial_sum(adj_offsets_.begin(), adj_offsets_.end(), adj_offsets_.begin());
    adj_.resize(adj_offsets_.back());
    std::vector<Index> fill(adj_offsets_.begin(), adj_offsets_.end() - 1);
    for (std::size_t t = 0; t < nt; ++t) {
        const auto [a, b] = net_.throat_pores[t];
        adj_[fill[a]++] = {static_cast<Index>(t), b};
        adj_[fill[b]++] = {static_cast<Index>(t), a};
    }
    open_.resize(nt);
    for (std::size_t t = 0; t < nt; ++t)
        open_[t] = std::isfinite(net_.throat_entry_pressure[t]) ? 1 : 0;

    state_.assign(np, PoreState::water);
    invaded_.assign(nt, 0);
    drained_at_.assign(np, nan);
    refilled_at_.assign(np, nan);
    entry_throat_.assign(np, -1);
    visit_mark_.assign(np, 0);
    visit_search_.assign(np, 0);
    if (trapping_)
        label_components(true); // water not reaching the water reservoir is trapped
}

// Both phases are connected through every open throat between two pores holding them (YADE's
// reservoir flood-fill: adjacency, no throat test).
bool Invasion::defending_edge(Index t, bool /*drainage*/) const {
    return open_[t] != 0;
}

double Invasion::threshold(Index t, Index q, bool drainage) const {
    const double pe = net_.throat_entry_pressure[t];
    if (drainage)
        return net_.pore_drainage_pressure.empty() ? pe
                                                   : std::max(pe, net_.pore_drainage_pressure[q]);
    return net_.pore_imbibition_pressure.empty() ? pe
                                                 : std::min(pe, net_.pore_imbibition_pressure[q]);
}

void Invasion::apply_suction(double s, std::vector<InvasionEvent>* events) {
    if (s >= suction_)
        drain_to(s, events);
    else
        imbibe_to(s, events);
}

void Invasion::restore(std::span<const PoreState> state, double s,
                       std::span<const double> drained_at) {
    const std::size_t np = net_.pore_count;
    if (state.size() != np || (!drained_at.empty() && drained_at.size() != np))
        throw InputError("invasion: restore with " + std::to_string(state.size()) + " states and " +
                         std::to_string(drained_at.size()) + " drainage suctions for " +
                         std::to_string(np) + " pores");
    if (!(s >= 0.0) || !std::isfinite(s))
        throw InputError("invasion: restore at suction " + std::to_string(s) +
                         " Pa, expected a finite suction >= 0");
    for (std::size_t p = 0; p < np; ++p) {
        const bool water = holds_water(state[p]) || net_.water_reservoir[p];
        state_[p] = water ? PoreState::water : PoreState::air;
        drained_at_[p] = water ? nan : (drained_at.empty() ? s : drained_at[p]);
    }
    std::fill(refilled_at_.begin(), refilled_at_.end(), nan);
    std::fill(entry_throat_.begin(), entry_throat_.end(), -1);
    suction_ = s;
    if (trapping_) {
        label_components(false); // air cut off from the air reservoir
        label_components(true);  // water cut off from the water reservoir
    }
    std::fill(invaded_.begin(), invaded_.end(), 0);
    update_throats(true);
}

void Invasion::drain_to(double s, std::vector<InvasionEvent>* events) {
    if (!(s >= suction_))
        throw InputError("invasion: drainage to suction " + std::to_string(s) +
                         " Pa below the current " + std::to_string(suction_) + " Pa");
    step(s, true, events);
}

void Invasion::imbibe_to(double s, std::vector<InvasionEvent>* events) {
    if (!(s <= suction_) || !(s >= 0.0))
        throw InputError("invasion: imbibition to suction " + std::to_string(s) +
                         " Pa, expected 0 <= s <= the current " + std::to_string(suction_) + " Pa");
    step(s, false, events);
}

// Components of the defending phase (connected pores only) with their outlet counts; components
// without an outlet are trapped.
void Invasion::label_components(bool drainage) {
    const PoreState def = drainage ? PoreState::water : PoreState::air;
    const PoreState def_trap = drainage ? PoreState::trapped_water : PoreState::trapped_air;
    const auto& outlet = drainage ? net_.water_reservoir : net_.air_reservoir;
    component_.assign(net_.pore_count, -1);
    component_outlets_.clear();
    std::vector<Index> members;
    for (std::size_t start = 0; start < net_.pore_count; ++start) {
        if (state_[start] != def || component_[start] >= 0)
            continue;
        const Index id = static_cast<Index>(component_outlets_.size());
        members.clear();
        members.push_back(static_cast<Index>(start));
        component_[start] = id;
        Index outlets = 0;
        for (std::size_t h = 0; h < members.size(); ++h) {
            const Index x = members[h];
            outlets += outlet[x] ? 1 : 0;
            for (Index e = adj_offsets_[x]; e < adj_offsets_[x + 1]; ++e) {
                const auto [t, y] = adj_[e];
                if (defending_edge(t, drainage) && state_[y] == def && component_[y] < 0) {
                    component_[y] = id;
                    members.push_back(y);
                }
            }
        }
        component_outlets_.push_back(outlets);
        if (outlets == 0 && trapping_)
            for (Index x : members) {
                state_[x] = def_trap;
                component_[x] = -1;
            }
    }
}

// Pore v has just left the defending phase: find the pieces its component falls into by
// interleaved breadth-first searches from v's defending neighbours; stop as soon as at most one
// search is still running, so the work is bounded by the smaller pieces. Pieces without an
// outlet are trapped.
void Invasion::remove_defending(Index v, bool drainage) {
    const PoreState def = drainage ? PoreState::water : PoreState::air;
    const PoreState def_trap = drainage ? PoreState::trapped_water : PoreState::trapped_air;
    const auto& outlet = drainage ? net_.water_reservoir : net_.air_reservoir;
    const Index comp = component_[v];
    component_[v] = -1;
    std::vector<Index> starts;
    for (Index e = adj_offsets_[v]; e < adj_offsets_[v + 1]; ++e) {
        const auto [t, y] = adj_[e];
        if (defending_edge(t, drainage) && state_[y] == def &&
            std::find(starts.begin(), starts.end(), y) == starts.end())
            starts.push_back(y);
    }
    if (starts.size() <= 1 || comp < 0)
        return;
    const int m = static_cast<int>(starts.size());
    if (++visit_stamp_ == 0) {
        std::fill(visit_mark_.begin(), visit_mark_.end(), 0);
        visit_stamp_ = 1;
    }
    std::vector<std::vector<Index>> queue(m);
    std::vector<std::size_t> head(m, 0);
    std::vector<int> group(m), running(m, 1);
    std::iota(group.begin(), group.end(), 0);
    const auto find = [&](int i) {
        while (group[i] != i)
            i = group[i] = group[group[i]];
        return i;
    };
    for (int i = 0; i < m; ++i) {
        queue[i].push_back(starts[i]);
        visit_mark_[starts[i]] = visit_stamp_;
        visit_search_[starts[i]] = i;
    }
    int live = m;
    while (live > 1) {
        for (int i = 0; i < m && live > 1; ++i) {
            if (head[i] == queue[i].size())
                continue;
            const Index x = queue[i][head[i]++];
            for (Index e = adj_offsets_[x]; e < adj_offsets_[x + 1]; ++e) {
                const auto [t, y] = adj_[e];
                if (!defending_edge(t, drainage) || state_[y] != def)
                    continue;
                if (visit_mark_[y] != visit_stamp_) {
                    visit_mark_[y] = visit_stamp_;
                    visit_search_[y] = i;
                    queue[i].push_back(y);
                } else {
                    const int gi = find(i), gj = find(visit_search_[y]);
                    if (gi != gj) {
                        group[gj] = gi;
                        running[gi] += running[gj];
                        --live;
                    }
                }
            }
            if (head[i] == queue[i].size() && --running[find(i)] == 0)
                --live;
        }
    }
    // Pieces found completely (exhausted groups); the one group still running is the rest.
    int rest = -1;
    for (int i = 0; i < m; ++i) {
        const int g = find(i);
        if (g == i && running[g] > 0)
            rest = g;
    }
    for (int g = 0; g < m; ++g) {
        if (find(g) != g || g == rest)
            continue;
        Index outlets = 0;
        for (int i = 0; i < m; ++i)
            if (find(i) == g)
                for (Index x : queue[i])
                    outlets += outlet[x] ? 1 : 0;
        component_outlets_[comp] -= outlets;
        const Index id = static_cast<Index>(component_outlets_.size());
        component_outlets_.push_back(outlets);
        for (int i = 0; i < m; ++i) {
            if (find(i) != g)
                continue;
            for (Index x : queue[i]) {
                if (outlets == 0) {
                    state_[x] = def_trap;
                    component_[x] = -1;
                } else {
                    component_[x] = id;
                }
            }
        }
    }
    if (rest >= 0 && component_outlets_[comp] == 0) {
        // The rest lost the last outlet: trap it all.
        std::vector<Index> stack{starts[rest]};
        for (int i = 0; i < m; ++i)
            if (find(i) == rest)
                stack.push_back(starts[i]);
        while (!stack.empty()) {
            const Index x = stack.back();
            stack.pop_back();
            if (state_[x] != def)
                continue;
            state_[x] = def_trap;
            component_[x] = -1;
            for (Index e = adj_offsets_[x]; e < adj_offsets_[x + 1]; ++e) {
                const auto [t, y] = adj_[e];
                if (defending_edge(t, drainage) && state_[y] == def)
                    stack.push_back(y);
            }
        }
    }
}

void Invasion::step(double s, bool drainage, std::vector<InvasionEvent>* events) {
    const PoreState inv = drainage ? PoreState::air : PoreState::water;
    const PoreState inv_trap = drainage ? PoreState::trapped_air : PoreState::trapped_water;
    const PoreState def = drainage ? PoreState::water : PoreState::air;
    const PoreState def_trap = drainage ? PoreState::trapped_water : PoreState::trapped_air;
    const auto& outlet = drainage ? net_.water_reservoir : net_.air_reservoir;
    const std::size_t np = net_.pore_count;

    const bool forward =
        trapping_ && (algorithm_ == TrappingAlgorithm::forward ||
                      std::find(state_.begin(), state_.end(), inv_trap) != state_.end());
    if (forward)
        label_components(drainage);

    std::priority_queue<Candidate, std::vector<Candidate>, Later> heap;
    // Best key queued so far per pore: a candidate no better than it is not queued (fewer heap
    // operations; the order of events is unchanged since only the best entry of a pore can win).
    best_key_.assign(np, std::numeric_limits<double>::infinity());
    std::vector<Index> pending;
    // Queue the candidates next to newly invading pores; a trapped cluster of the invading phase
    // that they touch joins it at once.
    const auto join_cluster = [&](Index k) {
        std::vector<Index> stack{k};
        while (!stack.empty()) {
            const Index x = stack.back();
            stack.pop_back();
            if (state_[x] != inv_trap)
                continue;
            state_[x] = inv;
            pending.push_back(x);
            for (Index e = adj_offsets_[x]; e < adj_offsets_[x + 1]; ++e) {
                const auto [t, y] = adj_[e];
                if (open_[t] && state_[y] == inv_trap)
                    stack.push_back(y);
            }
        }
    };
    const auto flush_pending = [&] {
        while (!pending.empty()) {
            const Index q = pending.back();
            pending.pop_back();
            for (Index e = adj_offsets_[q]; e < adj_offsets_[q + 1]; ++e) {
                const auto [t, k] = adj_[e];
                if (!open_[t])
                    continue;
                if (state_[k] == def && !outlet[k]) {
                    const double th = threshold(t, k, drainage);
                    const double key = drainage ? th : -th;
                    if (key < best_key_[k]) {
                        best_key_[k] = key;
                        heap.push({key, k, t});
                    }
                } else if (state_[k] == inv_trap) {
                    join_cluster(k);
                }
            }
        }
    };
    for (std::size_t p = 0; p < np; ++p)
        if (state_[p] == inv)
            pending.push_back(static_cast<Index>(p));
    std::reverse(pending.begin(), pending.end());
    flush_pending();
    if (drainage && s > 0.0)
        for (std::size_t p = 0; p < np; ++p)
            if (net_.air_reservoir[p] && state_[p] == def)
                heap.push({net_.air_reservoir_entry_pressure.empty()
                               ? 0.0
                               : net_.air_reservoir_entry_pressure[p],
                           static_cast<Index>(p), -1});

    struct Tentative {
        Index pore, throat;
        double threshold;
    };
    std::vector<Tentative> sequence;
    double running = suction_;
    const auto record = [&](Index q, Index t, double th) {
        running = drainage ? std::max(running, th) : std::min(running, th);
        if (drainage) {
            drained_at_[q] = running;
            entry_throat_[q] = t;
        } else {
            refilled_at_[q] = running;
        }
        if (events)
            events->push_back({q, t, th, running});
    };
    while (!heap.empty()) {
        const Candidate c = heap.top();
        const double th = drainage ? c.key : -c.key;
        if (drainage ? !(th <= s) : !(th >= s))
            break;
        heap.pop();
        if (state_[c.pore] != def)
            continue; // stale: entered already, or trapped meanwhile
        state_[c.pore] = inv;
        if (forward) {
            record(c.pore, c.throat, th);
            remove_defending(c.pore, drainage);
        } else {
            sequence.push_back({c.pore, c.throat, th});
        }
        pending.push_back(c.pore);
        flush_pending();
    }

    if (!forward) {
        std::vector<std::uint8_t> valid(sequence.size(), 1);
        if (trapping_) {
            // Trapping afterwards: go back in time, adding the entered pores to the defending
            // phase; an entry was possible only if the pore's cluster then had an outlet.
            OutletUnionFind uf(np);
            for (std::size_t p = 0; p < np; ++p)
                if (state_[p] == def)
                    uf.add(static_cast<Index>(p), outlet[p] != 0);
            for (std::size_t t = 0; t < net_.throat_pores.size(); ++t) {
                const auto [a, b] = net_.throat_pores[t];
                if (defending_edge(static_cast<Index>(t), drainage) && uf.present(a) &&
                    uf.present(b))
                    uf.join(a, b);
            }
            std::vector<Index> cut_off;
            for (std::size_t p = 0; p < np; ++p)
                if (state_[p] == def && !uf.outlet[uf.find(static_cast<Index>(p))])
                    cut_off.push_back(static_cast<Index>(p));
            for (std::size_t k = sequence.size(); k-- > 0;) {
                const Index q = sequence[k].pore;
                uf.add(q, false);
                for (Index e = adj_offsets_[q]; e < adj_offsets_[q + 1]; ++e) {
                    const auto [t, y] = adj_[e];
                    if (defending_edge(t, drainage) && uf.present(y))
                        uf.join(q, y);
                }
                valid[k] = uf.outlet[uf.find(q)];
            }
            for (Index p : cut_off)
                state_[p] = def_trap;
        }
        for (std::size_t k = 0; k < sequence.size(); ++k) {
            if (valid[k])
                record(sequence[k].pore, sequence[k].throat, sequence[k].threshold);
            else
                state_[sequence[k].pore] = def_trap;
        }
    }
    // Complete drainage ends at the suction its last event needed.
    suction_ = std::isinf(s) && drainage ? running : s;
    update_throats(drainage);
}

void Invasion::update_throats(bool drainage) {
    for (std::size_t t = 0; t < net_.throat_pores.size(); ++t) {
        const auto [a, b] = net_.throat_pores[t];
        if (holds_water(state_[a]) || holds_water(state_[b]))
            invaded_[t] = 0;
        else if (drainage && open_[t] && state_[a] == PoreState::air &&
                 state_[b] == PoreState::air && net_.throat_entry_pressure[t] <= suction_)
            invaded_[t] = 1;
    }
}

double degree_of_saturation(std::span<const PoreState> state, std::span<const double> volume,
                            std::span<const std::uint8_t> counted) {
    double water = 0.0, total = 0.0;
    for (std::size_t p = 0; p < state.size(); ++p) {
        if (!counted.empty() && !counted[p])
            continue;
        total += volume[p];
        if (holds_water(state[p]))
            water += volume[p];
    }
    return total > 0.0 ? water / total : 1.0;
}

} // namespace dempnm::pnm
