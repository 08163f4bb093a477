#include "dempnm/coupling/capillary.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/core/timer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

namespace dempnm::coupling {

ThroatRadius parse_throat_radius(const std::string& text, const std::string& key) {
    if (text == "msp")
        return ThroatRadius::msp;
    if (text == "inscribed")
        return ThroatRadius::inscribed;
    if (text == "equivalent")
        return ThroatRadius::equivalent;
    throw InputError(key + " = '" + text + "', expected 'msp', 'inscribed' or 'equivalent'");
}

dem::BetaRule parse_beta_rule(const std::string& text, const std::string& key) {
    if (text == "smaller")
        return dem::BetaRule::smaller;
    if (text == "min")
        return dem::BetaRule::min;
    if (text == "mean")
        return dem::BetaRule::mean;
    if (text == "edge")
        return dem::BetaRule::edge;
    throw InputError(key + " = '" + text + "', expected 'smaller', 'min', 'mean' or 'edge'");
}

const char* to_string(ThroatRadius r) {
    switch (r) {
    case ThroatRadius::msp:
        return "msp";
    case ThroatRadius::inscribed:
        return "inscribed";
    case ThroatRadius::equivalent:
        return "equivalent";
    }
    return "?";
}

const char* to_string(dem::BetaRule r) {
    switch (r) {
    case dem::BetaRule::smaller:
        return "smaller";
    case dem::BetaRule::min:
        return "min";
    case dem::BetaRule::mean:
        return "mean";
    case dem::BetaRule::edge:
        return "edge";
    }
    return "?";
}

double throat_radius(const pnm::PoreNetwork& net, Index t, ThroatRadius choice) {
    const auto k = static_cast<std::size_t>(t);
    switch (choice) {
    case ThroatRadius::msp:
        return net.throat_msp_radius[k];
    case ThroatRadius::inscribed:
        return net.throat_inscribed_radius[k];
    case ThroatRadius::equivalent:
        return net.throat_equivalent_radius[k];
    }
    return 0.0;
}

std::vector<double> particle_beta(const pnm::PoreNetwork& net,
                                  std::span<const std::uint8_t> throat_invaded, ThroatRadius radius,
                                  double no_throat_beta) {
    std::vector<double> beta(net.sphere_count, no_throat_beta);
    for (std::size_t p = 0; p < net.sphere_count; ++p) {
        double all = 0.0, water = 0.0;
        for (Index t : net.throats_of_particle(static_cast<Index>(p))) {
            const double r = throat_radius(net, t, radius);
            all += r * r;
            if (!throat_invaded[static_cast<std::size_t>(t)])
                water += r * r;
        }
        if (all > 0.0)
            beta[p] = water / all;
    }
    return beta;
}

dem::PairValueTable edge_beta(const pnm::PoreNetwork& net,
                              std::span<const std::uint8_t> throat_invaded, ThroatRadius radius,
                              std::span<const std::int64_t> vertex_id) {
    struct Entry {
        std::uint64_t key;
        double all, water;
    };
    std::vector<Entry> entries;
    entries.reserve(3 * net.throat_count());
    for (std::size_t t = 0; t < net.throat_count(); ++t) {
        const auto& v = net.throat_vertices[t];
        const double r = throat_radius(net, static_cast<Index>(t), radius);
        const double w = throat_invaded[t] ? 0.0 : r * r;
        for (int a = 0; a < 3; ++a) {
            const Index p = v[static_cast<std::size_t>(a)];
            const Index q = v[static_cast<std::size_t>((a + 1) % 3)];
            if (pnm::is_wall_vertex(p) || pnm::is_wall_vertex(q))
                continue;
            entries.push_back({dem::PairValueTable::key_of(vertex_id[static_cast<std::size_t>(p)],
                                                           vertex_id[static_cast<std::size_t>(q)]),
                               r * r, w});
        }
    }
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.key < b.key; });
    dem::PairValueTable table;
    for (std::size_t k = 0; k < entries.size();) {
        double all = 0.0, water = 0.0;
        std::size_t m = k;
        for (; m < entries.size() && entries[m].key == entries[k].key; ++m) {
            all += entries[m].all;
            water += entries[m].water;
        }
        if (all > 0.0) {
            table.key.push_back(entries[k].key);
            table.value.push_back(water / all);
        }
        k = m;
    }
    return table;
}

ParticleVertexMap::ParticleVertexMap(const dem::System& s)
    : vertex_id_(s.particles.id.begin(), s.particles.id.end()) {
    std::sort(vertex_id_.begin(), vertex_id_.end());
    if (std::adjacent_find(vertex_id_.begin(), vertex_id_.end()) != vertex_id_.end())
        throw InputError("coupling: two particles share a stable id; the particle-to-network map "
                         "needs unique ids");
}

std::size_t ParticleVertexMap::vertex_of_id(std::int64_t id) const {
    const auto it = std::lower_bound(vertex_id_.begin(), vertex_id_.end(), id);
    if (it == vertex_id_.end() || *it != id)
        throw InputError("coupling: particle id " + std::to_string(id) +
                         " is not in the network's map (the packing changed since it was built)");
    return static_cast<std::size_t>(it - vertex_id_.begin());
}

std::vector<std::size_t> ParticleVertexMap::dem_index(const dem::System& s) const {
    if (s.particles.size() != vertex_id_.size())
        throw InputError("coupling: the packing has " + std::to_string(s.particles.size()) +
                         " particles, the network map " + std::to_string(vertex_id_.size()));
    std::vector<std::size_t> index(vertex_id_.size());
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        index[vertex_of_id(s.particles.id[p])] = p;
    return index;
}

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

void CapillaryCoupling::update(dem::System& s, const pnm::Specimen& outline, double axial_strain) {
    Timer timer;
    const std::size_t n = s.particles.size();
    map_ = std::make_shared<ParticleVertexMap>(s);
    const std::vector<std::size_t> index = map_->dem_index(s);
    build_ids_.assign(map_->ids().begin(), map_->ids().end());
    build_positions_.resize(n);
    std::vector<double> radii(n);
    for (std::size_t v = 0; v < n; ++v) {
        build_positions_[v] = s.particles.position[index[v]];
        radii[v] = s.particles.radius[index[v]];
    }
    r_min_ = n ? *std::min_element(radii.begin(), radii.end()) : 0.0;
    strain_at_build_ = axial_strain;
    built_ = true;
    build_outline_ = outline;
    const bool pressure_model = opt_.model == WaterModel::pore_pressure;
    if (s.particles.beta.size() != n)
        s.particles.beta.assign(n, 1.0);

    if (!(opt_.suction > 0.0)) { // saturated at zero suction: no capillary force, no network
        s.capillary = dem::CapillaryParams{};
        std::fill(s.particles.beta.begin(), s.particles.beta.end(), 1.0);
        s.capillary_pairs = dem::PairValueTable{};
        s.refresh_capillary();
        if (bridges_)
            bridges_->clear();
        fig_.degree_of_saturation = 1.0;
        fig_.mean_beta = 1.0;
        if (pressure_model) { // saturated at u_w = 0: no fluid force either
            net_.reset();
            pore_pressure_.clear();
            s.particles.fluid_force.clear();
            for (auto& w : s.planes)
                w.fluid_tension = 0.0;
            for (auto& c : s.cylinders)
                c.fluid_tension = 0.0;
        }
        return;
    }

    // The water's memory: the last network and its states, carried onto the new one (drain).
    const std::shared_ptr<const pnm::PoreNetwork> previous = net_;
    const std::vector<pnm::PoreState> previous_state = pore_state_;
    const std::vector<double> previous_drained = pore_drained_at_;
    try {
        net_ = std::make_shared<pnm::PoreNetwork>(
            pnm::build_pore_network(build_positions_, radii, outline, opt_.network));
    } catch (const InputError& e) {
        throw InputError(std::string("coupling: the pore network of the packing cannot be "
                                     "built: ") +
                         e.what());
    }
    const std::vector<std::uint8_t> counted =
        opt_.water_memory && previous && previous_state.size() == previous->pore_count()
            ? drain(previous.get(), previous_state, previous_drained)
            : drain();

    // Spheres without throats (hidden, D15) take the network's mean wetted fraction.
    double all = 0.0, water = 0.0;
    for (std::size_t t = 0; t < net_->throat_count(); ++t) {
        const double r = throat_radius(*net_, static_cast<Index>(t), opt_.radius);
        all += r * r;
        if (!throat_invaded_[t])
            water += r * r;
    }
    const std::vector<double> beta =
        particle_beta(*net_, throat_invaded_, opt_.radius, all > 0.0 ? water / all : 1.0);
    double beta_sum = 0.0;
    for (std::size_t v = 0; v < n; ++v) {
        s.particles.beta[index[v]] = beta[v];
        beta_sum += beta[v];
    }
    if (pressure_model) {
        // No attraction at contacts: the water acts through the pore pressure (β is reported).
        s.capillary = dem::CapillaryParams{};
        s.capillary_pairs = dem::PairValueTable{};
        s.refresh_capillary();
        refresh_fluid(s, outline);
    } else {
        s.capillary.suction = opt_.suction;
        s.capillary.rule = opt_.rule;
        s.capillary.gap_fraction = opt_.gap_fraction;
        s.capillary_pairs = opt_.rule == dem::BetaRule::edge
                                ? edge_beta(*net_, throat_invaded_, opt_.radius, map_->ids())
                                : dem::PairValueTable{};
        s.refresh_capillary();
    }
    if (bridges_) { // the drained edges of the new network (the bridges themselves carry over)
        bridges_->attach(s, bridge_fluid());
        bridges_->set_edges(opt_.rule == dem::BetaRule::edge && !pressure_model
                                ? s.capillary_pairs
                                : edge_beta(*net_, throat_invaded_, opt_.radius, map_->ids()));
    }

    fig_.degree_of_saturation = pnm::degree_of_saturation(pore_state_, net_->pore_volume, counted);
    fig_.mean_beta = n ? beta_sum / static_cast<double>(n) : 1.0;
    fig_.pores = net_->pore_count();
    fig_.throats = net_->throat_count();
    fig_.air_pores = static_cast<std::size_t>(
        std::count_if(pore_state_.begin(), pore_state_.end(),
                      [](pnm::PoreState x) { return !pnm::holds_water(x); }));
    fig_.trapped_water_pores = static_cast<std::size_t>(
        std::count(pore_state_.begin(), pore_state_.end(), pnm::PoreState::trapped_water));
    fig_.hidden_spheres = net_->hidden_sphere_count;
    ++fig_.network_builds;
    fig_.last_build_seconds = timer.seconds();
    fig_.network_seconds += fig_.last_build_seconds;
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
        double water_drained = 0.0;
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
                water_drained =
                    std::max(water_drained, carried_drained.empty() ? 0.0 : carried_drained[q]);
            }
        }
        if (water > air)
            carried[p] = pnm::PoreState::water;
        else if (air > water) {
            carried[p] = pnm::PoreState::air;
            if (!carried_drained.empty())
                carried_drained[p] = water_drained;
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

void CapillaryCoupling::refresh_fluid(dem::System& s, const pnm::Specimen& outline) {
    if (opt_.model != WaterModel::pore_pressure || !net_ || !map_ ||
        pore_pressure_.size() != net_->pore_count())
        return;
    const std::size_t n = s.particles.size();
    const std::vector<std::size_t> index = map_->dem_index(s);
    std::vector<Vec3> x(n);
    std::vector<double> r(n);
    for (std::size_t v = 0; v < n; ++v) {
        x[v] = s.particles.position[index[v]];
        r[v] = s.particles.radius[index[v]];
    }
    const FluidForces f = fluid_forces(*net_, x, r, outline, pore_pressure_, pore_state_);
    s.particles.fluid_force.resize(n);
    for (std::size_t v = 0; v < n; ++v)
        s.particles.fluid_force[index[v]] = f.sphere_force[v];
    // The walls of the outline take the water's pull on their face.
    const std::uint8_t mask = outline.wall_mask();
    for (auto& w : s.planes) {
        w.fluid_tension = 0.0;
        for (int face = 0; face < pnm::wall_count; ++face)
            if ((mask & (1u << face)) && outline.wall(face).normal.dot(w.normal) > 0.999)
                w.fluid_tension = f.face_tension[static_cast<std::size_t>(face)];
    }
    for (auto& c : s.cylinders)
        c.fluid_tension = 0.0;
    if (opt_.lateral_pull_on_cylinder && !s.cylinders.empty() &&
        outline.shape == pnm::SpecimenShape::cylinder)
        s.cylinders[0].fluid_tension = f.face_tension[lateral_face];
    else if (outline.shape == pnm::SpecimenShape::cylinder)
        balance_axial_resultant(s, outline.axis);
    fig_.face_tension = f.face_tension;
    fig_.face_wet_fraction = f.face_wet_fraction;
    fig_.water_air_facets = f.water_air_facets;
    ++fig_.fluid_refreshes;
}

void CapillaryCoupling::balance_axial_resultant(dem::System& s, int axis) {
    // The water's force on everything it touches has no resultant. The platens take its mean
    // tension over their whole area, but the cells next to them reach only the footprint of the
    // hull through the sphere centres: where the platens' wetting differs (drainage from the top:
    // the bottom wetted, the top dry), the particles' vertical fluid forces and the platens' pull
    // differ by about (T_bottom − T_top) × the annulus between footprint and rim. A membrane, a
    // pressure on the mantle, cannot take it, and the specimen would drift along its axis
    // (measured on 500 spheres at s = 40 kPa: net stress 7.5 kPa at the top platen for 10, the
    // unbalanced-force ratio 0.03). The residual is spread over the particles that the water
    // pulls along the axis, in proportion to that pull (docs/coupling.md).
    auto& force = s.particles.fluid_force;
    double residual = 0.0, weight = 0.0;
    for (const Vec3& f : force) {
        residual += f[axis];
        weight += std::abs(f[axis]);
    }
    for (const auto& w : s.planes)
        residual += w.fluid_tension * w.area * w.normal[axis];
    fig_.axial_fluid_residual = residual;
    if (!(weight > 0.0) || residual == 0.0)
        return;
    const double k = residual / weight;
    for (Vec3& f : force)
        f[axis] -= k * std::abs(f[axis]);
}

BridgeFluid CapillaryCoupling::bridge_fluid() const {
    BridgeFluid f;
    f.suction = opt_.suction;
    f.surface_tension = opt_.network.surface_tension;
    f.contact_angle = opt_.network.contact_angle;
    return f;
}

void CapillaryCoupling::restore_network(dem::System& s) {
    // The bridges' state came with load_state; they act on the restored System.
    if (bridges_ && bridges_->active())
        bridges_->attach(s, bridge_fluid());
    // The network is rebuilt for the pore-pressure forces, and for the water's memory (the next
    // build carries its states) in either model.
    if ((opt_.model != WaterModel::pore_pressure && !opt_.water_memory) || !built_ ||
        !(opt_.suction > 0.0) || build_ids_.empty())
        return;
    map_ = std::make_shared<ParticleVertexMap>(s);
    if (!std::equal(build_ids_.begin(), build_ids_.end(), map_->ids().begin(), map_->ids().end()))
        throw InputError("coupling: the restored packing's particle ids differ from those of the "
                         "saved network build");
    const std::vector<std::size_t> index = map_->dem_index(s);
    std::vector<double> radii(index.size());
    for (std::size_t v = 0; v < index.size(); ++v)
        radii[v] = s.particles.radius[index[v]];
    net_ = std::make_shared<pnm::PoreNetwork>(
        pnm::build_pore_network(build_positions_, radii, build_outline_, opt_.network));
    if (saved_state_.size() == net_->pore_count() &&
        saved_invaded_.size() == net_->throat_count() &&
        saved_drained_.size() == net_->pore_count()) {
        // The saved states, not a new drainage: with the memory they depend on the history.
        pore_state_ = saved_state_;
        throat_invaded_ = saved_invaded_;
        pore_drained_at_ = saved_drained_;
        if (opt_.model == WaterModel::pore_pressure)
            pore_pressure_ = pore_pressures(*net_, pore_state_, pore_drained_at_, opt_.suction,
                                            opt_.trapped_pressure);
    } else if (opt_.water_memory) {
        throw InputError("coupling: the checkpoint's water states (" +
                         std::to_string(saved_state_.size()) +
                         " pores) do not fit the network "
                         "rebuilt from its build positions (" +
                         std::to_string(net_->pore_count()) + " pores)");
    } else {
        (void)drain();
    }
}

bool CapillaryCoupling::needs_update(const dem::System& s, double axial_strain) const {
    if (!built_)
        return true;
    if (!(opt_.suction > 0.0))
        return false; // nothing depends on the geometry
    if (std::abs(axial_strain - strain_at_build_) > opt_.update_strain)
        return true;
    if (s.particles.size() != build_ids_.size())
        return true;
    // Displacements since the build, in vertex order (fixed-order sums below).
    const std::size_t n = s.particles.size();
    std::vector<Vec3> u(n);
    for (std::size_t p = 0; p < n; ++p) {
        const auto it = std::lower_bound(build_ids_.begin(), build_ids_.end(), s.particles.id[p]);
        if (it == build_ids_.end() || *it != s.particles.id[p])
            return true;
        const auto v = static_cast<std::size_t>(it - build_ids_.begin());
        u[v] = s.particles.position[p] - build_positions_[v];
    }
    const double limit2 = std::pow(opt_.update_displacement * r_min_, 2);
    const AffineFit fit = affine_fit(build_positions_, u);
    for (std::size_t v = 0; v < n; ++v)
        if (fit.residual(build_positions_[v], u[v]).squaredNorm() > limit2)
            return true;
    return false;
}

AffineFit affine_fit(std::span<const Vec3> x0, std::span<const Vec3> u) {
    AffineFit f;
    const std::size_t n = x0.size();
    if (n == 0 || u.size() != n)
        return f;
    Vec3 xm = Vec3::Zero(), um = Vec3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
        xm += x0[k];
        um += u[k];
    }
    xm /= static_cast<double>(n);
    um /= static_cast<double>(n);
    Mat3 xx = Mat3::Zero(), xu = Mat3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3 dx = x0[k] - xm;
        xx += dx * dx.transpose();
        xu += dx * (u[k] - um).transpose();
    }
    f.centre = xm;
    f.translation = um;
    // Least squares u − ū ≈ G (x0 − x̄): (Σ dx dxᵀ) Gᵀ = Σ dx duᵀ, solved with the adjugate,
    // A⁻¹ = adj(A)/det(A) (columns of adj(A)ᵀ are cross products of A's columns). A packing spans
    // three dimensions, so the matrix is regular; otherwise keep the translation alone.
    const Vec3 c0 = xx.col(0), c1 = xx.col(1), c2 = xx.col(2);
    const double det = c0.dot(c1.cross(c2));
    if (!(std::abs(det) > 1e-12 * std::pow(xx.trace(), 3)))
        return f;
    Mat3 inv;
    inv.row(0) = c1.cross(c2).transpose();
    inv.row(1) = c2.cross(c0).transpose();
    inv.row(2) = c0.cross(c1).transpose();
    inv /= det;
    f.gradient = (inv * xu).transpose();
    return f;
}

bool CapillaryCoupling::maybe_update(dem::System& s, const pnm::Specimen& outline,
                                     double axial_strain) {
    if (!needs_update(s, axial_strain)) {
        refresh_fluid(s, outline);
        return false;
    }
    update(s, outline, axial_strain);
    return true;
}

// --- State bytes (host byte order; read back by the same build) --------------------------------
namespace {

class Bytes {
  public:
    template <class T> void put(const T& v) {
        const auto* p = reinterpret_cast<const char*>(&v);
        out.append(p, sizeof(T));
    }
    template <class T> void put_vector(const std::vector<T>& v) {
        put<std::uint64_t>(v.size());
        out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
    std::string out;
};

class Unbytes {
  public:
    explicit Unbytes(const std::string& s) : s_(s) {}
    template <class T> T get() {
        need(sizeof(T));
        T v;
        std::memcpy(static_cast<void*>(&v), s_.data() + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    template <class T> std::vector<T> get_vector() {
        const auto n = get<std::uint64_t>();
        if (n > (s_.size() - at_) / sizeof(T))
            fail();
        std::vector<T> v(static_cast<std::size_t>(n));
        std::memcpy(static_cast<void*>(v.data()), s_.data() + at_, v.size() * sizeof(T));
        at_ += v.size() * sizeof(T);
        return v;
    }
    std::string get_string() {
        const auto n = get<std::uint64_t>();
        if (n > s_.size() - at_)
            fail();
        std::string v = s_.substr(at_, static_cast<std::size_t>(n));
        at_ += static_cast<std::size_t>(n);
        return v;
    }
    bool done() const { return at_ == s_.size(); }
    [[noreturn]] static void fail() {
        throw InputError("coupling: the saved coupling state is truncated or malformed");
    }

  private:
    void need(std::size_t n) const {
        if (s_.size() - at_ < n)
            fail();
    }
    const std::string& s_;
    std::size_t at_ = 0;
};

constexpr std::uint32_t state_magic_v1 = 0x43504c31; // "CPL1"
constexpr std::uint32_t state_magic_v2 = 0x43504c32; // "CPL2": + options and outline
constexpr std::uint32_t state_magic_v3 = 0x43504c33; // "CPL3": + the pendular bridges
constexpr std::uint32_t state_magic = 0x43504c34;    // "CPL4": + the water's memory

} // namespace

std::string CapillaryCoupling::save_state() const {
    Bytes b;
    b.put(state_magic);
    b.put(opt_.suction);
    b.put<std::uint8_t>(built_ ? 1 : 0);
    b.put(strain_at_build_);
    b.put(r_min_);
    b.put_vector(build_ids_);
    b.put_vector(build_positions_);
    b.put(fig_.degree_of_saturation);
    b.put(fig_.mean_beta);
    b.put<std::uint64_t>(fig_.pores);
    b.put<std::uint64_t>(fig_.throats);
    b.put<std::uint64_t>(fig_.air_pores);
    b.put<std::uint64_t>(fig_.trapped_water_pores);
    b.put<std::uint64_t>(fig_.hidden_spheres);
    b.put<std::uint64_t>(fig_.network_builds);
    b.put(fig_.network_seconds);
    b.put(fig_.last_build_seconds);
    // CPL2: the options a resumed run must share, and the outline of the last build.
    b.put<std::uint8_t>(static_cast<std::uint8_t>(opt_.model));
    b.put<std::uint8_t>(static_cast<std::uint8_t>(opt_.trapped_pressure));
    b.put<std::uint8_t>(static_cast<std::uint8_t>(opt_.rule));
    b.put<std::uint8_t>(static_cast<std::uint8_t>(opt_.radius));
    b.put<std::uint8_t>(opt_.trapping ? 1 : 0);
    b.put<std::uint8_t>(static_cast<std::uint8_t>(opt_.network.entry_pressure));
    b.put(opt_.gap_fraction);
    b.put(opt_.network.surface_tension);
    b.put(opt_.network.contact_angle);
    b.put(opt_.network.lateral_alpha);
    b.put(opt_.update_strain);
    b.put(opt_.update_displacement);
    const pnm::Specimen& o = build_outline_;
    b.put<std::uint8_t>(static_cast<std::uint8_t>(o.shape));
    b.put<std::int32_t>(o.axis);
    b.put(o.box_min);
    b.put(o.box_max);
    b.put(o.centre[0]);
    b.put(o.centre[1]);
    b.put(o.radius);
    b.put(o.axial_min);
    b.put(o.axial_max);
    b.put(fig_.face_tension);
    b.put(fig_.face_wet_fraction);
    b.put<std::uint64_t>(fig_.water_air_facets);
    b.put<std::uint64_t>(fig_.fluid_refreshes);
    // CPL3: the pendular bridges (their per-pair history and the drained edges).
    b.put<std::uint8_t>(opt_.pendular_bridges ? 1 : 0);
    const std::string bridges = bridges_ ? bridges_->save_state() : std::string();
    b.put<std::uint64_t>(bridges.size());
    b.out += bridges;
    // CPL4: the water's memory, the states of the last network (a resumed run carries them
    // onto its next network as the uninterrupted run does).
    b.put<std::uint8_t>(opt_.water_memory ? 1 : 0);
    std::vector<std::uint8_t> states(pore_state_.size());
    for (std::size_t p = 0; p < states.size(); ++p)
        states[p] = static_cast<std::uint8_t>(pore_state_[p]);
    b.put_vector(states);
    b.put_vector(throat_invaded_);
    b.put_vector(pore_drained_at_);
    return b.out;
}

void CapillaryCoupling::load_state(const std::string& bytes) {
    Unbytes u(bytes);
    const auto magic = u.get<std::uint32_t>();
    if (magic != state_magic && magic != state_magic_v3 && magic != state_magic_v2 &&
        magic != state_magic_v1)
        Unbytes::fail();
    if (magic != state_magic && magic != state_magic_v3 && opt_.pendular_bridges)
        throw InputError("coupling: the checkpoint's coupling state (" +
                         std::string(magic == state_magic_v1 ? "CPL1" : "CPL2") +
                         ") predates the pendular bridges, this run has "
                         "coupling.pendular_bridges on; resume with "
                         "coupling.pendular_bridges = off");
    const double suction = u.get<double>();
    if (suction != opt_.suction)
        throw InputError("coupling: the saved state is at suction " + std::to_string(suction) +
                         " Pa, this run at " + std::to_string(opt_.suction) + " Pa");
    built_ = u.get<std::uint8_t>() != 0;
    strain_at_build_ = u.get<double>();
    r_min_ = u.get<double>();
    build_ids_ = u.get_vector<std::int64_t>();
    build_positions_ = u.get_vector<Vec3>();
    fig_.degree_of_saturation = u.get<double>();
    fig_.mean_beta = u.get<double>();
    fig_.pores = u.get<std::uint64_t>();
    fig_.throats = u.get<std::uint64_t>();
    fig_.air_pores = u.get<std::uint64_t>();
    fig_.trapped_water_pores = u.get<std::uint64_t>();
    fig_.hidden_spheres = u.get<std::uint64_t>();
    fig_.network_builds = u.get<std::uint64_t>();
    fig_.network_seconds = u.get<double>();
    fig_.last_build_seconds = u.get<double>();
    // A resumed run must continue the same physics: refuse different coupling options.
    const auto same = [](bool ok, const std::string& key, const std::string& saved,
                         const std::string& now) {
        if (!ok)
            throw InputError("coupling: the checkpoint was made with " + key + " = " + saved +
                             ", this run has " + now +
                             "; resume with the checkpoint's coupling parameters");
    };
    if (magic != state_magic_v1) {
        const auto model = static_cast<WaterModel>(u.get<std::uint8_t>());
        same(model == opt_.model, "coupling.model", to_string(model), to_string(opt_.model));
        const auto trapped = static_cast<TrappedPressure>(u.get<std::uint8_t>());
        same(trapped == opt_.trapped_pressure, "coupling.trapped_pressure", to_string(trapped),
             to_string(opt_.trapped_pressure));
        const auto rule = static_cast<dem::BetaRule>(u.get<std::uint8_t>());
        same(rule == opt_.rule, "coupling.beta_rule", to_string(rule), to_string(opt_.rule));
        const auto radius = static_cast<ThroatRadius>(u.get<std::uint8_t>());
        same(radius == opt_.radius, "coupling.throat_radius", to_string(radius),
             to_string(opt_.radius));
        const bool trapping = u.get<std::uint8_t>() != 0;
        same(trapping == opt_.trapping, "coupling.trapping", trapping ? "true" : "false",
             opt_.trapping ? "true" : "false");
        const auto entry = u.get<std::uint8_t>();
        same(entry == static_cast<std::uint8_t>(opt_.network.entry_pressure),
             "coupling.entry_pressure", entry == 0 ? "msp" : "inscribed",
             opt_.network.entry_pressure == pnm::EntryPressureMethod::msp ? "msp" : "inscribed");
        const auto number = [&](double now, const std::string& key) {
            const double saved = u.get<double>();
            same(saved == now, key, std::to_string(saved), std::to_string(now));
        };
        number(opt_.gap_fraction, "coupling.gap_fraction");
        number(opt_.network.surface_tension, "coupling.surface_tension");
        number(opt_.network.contact_angle, "the contact angle");
        number(opt_.network.lateral_alpha, "coupling.lateral_alpha");
        number(opt_.update_strain, "coupling.update_strain");
        number(opt_.update_displacement, "coupling.update_displacement");
        pnm::Specimen& o = build_outline_;
        o.shape = static_cast<pnm::SpecimenShape>(u.get<std::uint8_t>());
        o.axis = u.get<std::int32_t>();
        o.box_min = u.get<Vec3>();
        o.box_max = u.get<Vec3>();
        o.centre[0] = u.get<double>();
        o.centre[1] = u.get<double>();
        o.radius = u.get<double>();
        o.axial_min = u.get<double>();
        o.axial_max = u.get<double>();
        fig_.face_tension = u.get<decltype(fig_.face_tension)>();
        fig_.face_wet_fraction = u.get<decltype(fig_.face_wet_fraction)>();
        fig_.water_air_facets = u.get<std::uint64_t>();
        fig_.fluid_refreshes = u.get<std::uint64_t>();
    }
    if (magic == state_magic || magic == state_magic_v3) {
        const bool pendular = u.get<std::uint8_t>() != 0;
        same(pendular == opt_.pendular_bridges, "coupling.pendular_bridges",
             pendular ? "on" : "off", opt_.pendular_bridges ? "on" : "off");
        const std::string bridges = u.get_string();
        if (bridges_)
            bridges_->load_state(bridges);
    }
    saved_state_.clear();
    saved_invaded_.clear();
    saved_drained_.clear();
    if (magic == state_magic) {
        const bool memory = u.get<std::uint8_t>() != 0;
        same(memory == opt_.water_memory, "coupling.water_memory", memory ? "true" : "false",
             opt_.water_memory ? "true" : "false");
        for (std::uint8_t x : u.get_vector<std::uint8_t>()) {
            if (x > static_cast<std::uint8_t>(pnm::PoreState::trapped_air))
                Unbytes::fail();
            saved_state_.push_back(static_cast<pnm::PoreState>(x));
        }
        saved_invaded_ = u.get_vector<std::uint8_t>();
        saved_drained_ = u.get_vector<double>();
    } else if (opt_.water_memory && built_ && opt_.suction > 0.0) {
        throw InputError("coupling: the checkpoint's coupling state (" +
                         std::string(magic == state_magic_v3   ? "CPL3"
                                     : magic == state_magic_v2 ? "CPL2"
                                                               : "CPL1") +
                         ") predates the water's memory across network rebuilds, this run has "
                         "coupling.water_memory = true; resume with coupling.water_memory = false");
    }
    if (!u.done() || build_positions_.size() != build_ids_.size())
        Unbytes::fail();
    net_.reset();
    map_.reset();
    pore_state_.clear();
    throat_invaded_.clear();
    pore_drained_at_.clear();
    pore_pressure_.clear();
}

} // namespace dempnm::coupling
