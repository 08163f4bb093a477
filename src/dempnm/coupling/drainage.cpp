// The coupling's drainage: the invasion graph of a specimen's network (reservoirs at the
// platens), the water's memory across network rebuilds, and the drainage of a new network.
#include "dempnm/coupling/capillary.hpp"

#include "dempnm/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace dempnm::coupling {

pnm::InvasionNetwork drainage_network(const pnm::PoreNetwork& net,
                                      std::vector<std::uint8_t>& counted, bool top_entry) {
    const int axis = net.specimen.axis;
    const auto top = static_cast<std::uint8_t>(1u << pnm::top_wall(axis));
    const auto bottom = static_cast<std::uint8_t>(1u << pnm::bottom_wall(axis));
    pnm::InvasionNetwork in;
    const std::size_t np = net.pore_count();
    in.pore_count = np;
    in.throat_pores = net.throat_pores;
    in.throat_entry_pressure = net.throat_entry_pressure;
    in.air_reservoir.assign(np, 0);
    in.water_reservoir.assign(np, 0);
    counted.assign(np, 0);
    for (std::size_t p = 0; p < np; ++p) {
        in.air_reservoir[p] = (net.pore_boundary[p] & top) ? 1 : 0;
        in.water_reservoir[p] = (net.pore_boundary[p] & bottom) ? 1 : 0;
        counted[p] = net.pore_boundary[p] == 0 ? 1 : 0;
    }
    if (std::count(in.air_reservoir.begin(), in.air_reservoir.end(), 1) == 0)
        throw InputError("coupling: no pore of the network touches the top platen (the air "
                         "reservoir)");
    if (top_entry) {
        // The air enters a top pore through the gaps along the platen: the easiest of its
        // throats that have the platen as a vertex (else of all its throats).
        const Index top_vertex = -1 - pnm::top_wall(axis);
        const double inf = std::numeric_limits<double>::infinity();
        in.air_reservoir_entry_pressure.assign(np, 0.0);
        for (std::size_t p = 0; p < np; ++p) {
            if (!in.air_reservoir[p])
                continue;
            double along = inf, any = inf;
            for (Index t : net.pore_throats[p]) {
                if (t < 0)
                    continue;
                const auto tu = static_cast<std::size_t>(t);
                const double pe = net.throat_entry_pressure[tu];
                any = std::min(any, pe);
                const auto& v = net.throat_vertices[tu];
                if (std::find(v.begin(), v.end(), top_vertex) != v.end())
                    along = std::min(along, pe);
            }
            in.air_reservoir_entry_pressure[p] = std::isfinite(along) ? along : any;
        }
    }
    return in;
}

std::size_t carry_pore_states(const pnm::PoreNetwork& from, std::span<const pnm::PoreState> state,
                              std::span<const double> drained_at, const pnm::PoreNetwork& to,
                              std::span<pnm::PoreState> carried,
                              std::span<double> carried_drained) {
    // A pore is its four vertices (sphere indices follow the ascending stable ids, so they are
    // the same in both networks; wall vertices are negative): sorted, they key the old pores.
    using Key = std::array<Index, 4>;
    const auto key = [](const std::array<Index, 4>& v) {
        Key k = v;
        std::sort(k.begin(), k.end());
        return k;
    };
    std::vector<std::pair<Key, Index>> old(from.pore_count());
    for (std::size_t p = 0; p < from.pore_count(); ++p)
        old[p] = {key(from.pore_vertices[p]), static_cast<Index>(p)};
    std::sort(old.begin(), old.end());
    std::size_t matched = 0;
    std::vector<std::uint8_t> is_matched(to.pore_count(), 0);
    for (std::size_t p = 0; p < to.pore_count(); ++p) {
        const Key k = key(to.pore_vertices[p]);
        const auto it = std::lower_bound(old.begin(), old.end(), std::make_pair(k, Index{-1}));
        if (it == old.end() || it->first != k)
            continue;
        const auto o = static_cast<std::size_t>(it->second);
        carried[p] = state[o];
        if (!drained_at.empty())
            carried_drained[p] = drained_at[o];
        is_matched[p] = 1;
        ++matched;
    }
    // A pore the new triangulation made (a flip) takes the phase of most of its carried
    // neighbours, so that a flip does not leave a lone pocket of the primary drainage's phase
    // among them; a tie, or no carried neighbour, keeps the primary drainage's.
    for (std::size_t p = 0; p < to.pore_count(); ++p) {
        if (is_matched[p])
            continue;
        int water = 0, air = 0;
        double air_drained = 0.0;
        for (Index t : to.pore_throats[p]) {
            if (t < 0)
                continue;
            const auto [a, b] = to.throat_pores[static_cast<std::size_t>(t)];
            const auto q = static_cast<std::size_t>(a == static_cast<Index>(p) ? b : a);
            if (!is_matched[q])
                continue;
            if (pnm::holds_water(carried[q])) {
                ++water;
            } else {
                ++air;
                air_drained =
                    std::max(air_drained, carried_drained.empty() ? 0.0 : carried_drained[q]);
            }
        }
        if (water > air)
            carried[p] = pnm::PoreState::water;
        else if (air > water) {
            carried[p] = pnm::PoreState::air;
            if (!carried_drained.empty())
                carried_drained[p] = air_drained;
        }
    }
    return matched;
}

std::vector<std::uint8_t> CapillaryCoupling::drain(const pnm::PoreNetwork* previous,
                                                   std::span<const pnm::PoreState> previous_state,
                                                   std::span<const double> previous_drained) {
    const bool pressure_model = opt_.model == WaterModel::pore_pressure;
    std::vector<std::uint8_t> counted;
    pnm::Invasion invasion(drainage_network(*net_, counted, pressure_model), opt_.trapping);
    invasion.drain_to(opt_.suction);
    if (previous != nullptr) {
        // The memory: every pore the new triangulation shares with the last one keeps its
        // phase (trapped clusters stay trapped, drained pores drained); the new pores take the
        // primary drainage's; then the drainage goes on where the new entry pressures let it.
        // Refilling at constant suction is not modelled: it needs the pore bodies' imbibition
        // thresholds, which the coupling's network does not have (docs/coupling.md).
        std::vector<pnm::PoreState> carried(invasion.pore_state().begin(),
                                            invasion.pore_state().end());
        std::vector<double> drained(invasion.pore_drainage_suction().begin(),
                                    invasion.pore_drainage_suction().end());
        fig_.carried_pores =
            carry_pore_states(*previous, previous_state, previous_drained, *net_, carried, drained);
        invasion.restore(carried, opt_.suction, drained);
        invasion.drain_to(opt_.suction);
    } else {
        fig_.carried_pores = 0;
    }
    pore_state_.assign(invasion.pore_state().begin(), invasion.pore_state().end());
    throat_invaded_.assign(invasion.throat_invaded().begin(), invasion.throat_invaded().end());
    pore_drained_at_.assign(invasion.pore_drainage_suction().begin(),
                            invasion.pore_drainage_suction().end());
    if (pressure_model)
        pore_pressure_ = pore_pressures(*net_, pore_state_, pore_drained_at_, opt_.suction,
                                        opt_.trapped_pressure);
    else
        pore_pressure_.clear();
    return counted;
}

} // namespace dempnm::coupling
