#include "dempnm/coupling/capillary.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/core/timer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

namespace dempnm::coupling {

ThroatRadius parse_throat_radius(const std::string& text, const std::string& key) {
    if (text == "msp") return ThroatRadius::msp;
    if (text == "inscribed") return ThroatRadius::inscribed;
    if (text == "equivalent") return ThroatRadius::equivalent;
    throw InputError(key + " = '" + text + "', expected 'msp', 'inscribed' or 'equivalent'");
}

dem::BetaRule parse_beta_rule(const std::string& text, const std::string& key) {
    if (text == "smaller") return dem::BetaRule::smaller;
    if (text == "min") return dem::BetaRule::min;
    if (text == "mean") return dem::BetaRule::mean;
    if (text == "edge") return dem::BetaRule::edge;
    throw InputError(key + " = '" + text + "', expected 'smaller', 'min', 'mean' or 'edge'");
}

const char* to_string(ThroatRadius r) {
    switch (r) {
    case ThroatRadius::msp: return "msp";
    case ThroatRadius::inscribed: return "inscribed";
    case ThroatRadius::equivalent: return "equivalent";
    }
    return "?";
}

const char* to_string(dem::BetaRule r) {
    switch (r) {
    case dem::BetaRule::smaller: return "smaller";
    case dem::BetaRule::min: return "min";
    case dem::BetaRule::mean: return "mean";
    case dem::BetaRule::edge: return "edge";
    }
    return "?";
}

double throat_radius(const pnm::PoreNetwork& net, Index t, ThroatRadius choice) {
    const auto k = static_cast<std::size_t>(t);
    switch (choice) {
    case ThroatRadius::msp: return net.throat_msp_radius[k];
    case ThroatRadius::inscribed: return net.throat_inscribed_radius[k];
    case ThroatRadius::equivalent: return net.throat_equivalent_radius[k];
    }
    return 0.0;
}

std::vector<double> particle_beta(const pnm::PoreNetwork& net,
                                  std::span<const std::uint8_t> throat_invaded,
                                  ThroatRadius radius, double no_throat_beta) {
    std::vector<double> beta(net.sphere_count, no_throat_beta);
    for (std::size_t p = 0; p < net.sphere_count; ++p) {
        double all = 0.0, water = 0.0;
        for (Index t : net.throats_of_particle(static_cast<Index>(p))) {
            const double r = throat_radius(net, t, radius);
            all += r * r;
            if (!throat_invaded[static_cast<std::size_t>(t)]) water += r * r;
        }
        if (all > 0.0) beta[p] = water / all;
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
            if (pnm::is_wall_vertex(p) || pnm::is_wall_vertex(q)) continue;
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
                                      std::vector<std::uint8_t>& counted) {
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
    if (s.particles.beta.size() != n) s.particles.beta.assign(n, 1.0);

    if (!(opt_.suction > 0.0)) { // saturated at zero suction: no capillary force, no network
        s.capillary = dem::CapillaryParams{};
        std::fill(s.particles.beta.begin(), s.particles.beta.end(), 1.0);
        s.capillary_pairs = dem::PairValueTable{};
        s.refresh_capillary();
        fig_.degree_of_saturation = 1.0;
        fig_.mean_beta = 1.0;
        return;
    }

    try {
        net_ = std::make_shared<pnm::PoreNetwork>(
            pnm::build_pore_network(build_positions_, radii, outline, opt_.network));
    } catch (const InputError& e) {
        throw InputError(std::string("coupling: the pore network of the packing cannot be "
                                     "built: ") +
                         e.what());
    }
    std::vector<std::uint8_t> counted;
    pnm::Invasion invasion(drainage_network(*net_, counted), opt_.trapping);
    invasion.drain_to(opt_.suction);
    pore_state_.assign(invasion.pore_state().begin(), invasion.pore_state().end());
    throat_invaded_.assign(invasion.throat_invaded().begin(), invasion.throat_invaded().end());

    // Spheres without throats (hidden, D15) take the network's mean wetted fraction.
    double all = 0.0, water = 0.0;
    for (std::size_t t = 0; t < net_->throat_count(); ++t) {
        const double r = throat_radius(*net_, static_cast<Index>(t), opt_.radius);
        all += r * r;
        if (!throat_invaded_[t]) water += r * r;
    }
    const std::vector<double> beta =
        particle_beta(*net_, throat_invaded_, opt_.radius, all > 0.0 ? water / all : 1.0);
    double beta_sum = 0.0;
    for (std::size_t v = 0; v < n; ++v) {
        s.particles.beta[index[v]] = beta[v];
        beta_sum += beta[v];
    }
    s.capillary.suction = opt_.suction;
    s.capillary.rule = opt_.rule;
    s.capillary.gap_fraction = opt_.gap_fraction;
    s.capillary_pairs = opt_.rule == dem::BetaRule::edge
                            ? edge_beta(*net_, throat_invaded_, opt_.radius, map_->ids())
                            : dem::PairValueTable{};
    s.refresh_capillary();

    fig_.degree_of_saturation =
        pnm::degree_of_saturation(pore_state_, net_->pore_volume, counted);
    fig_.mean_beta = n ? beta_sum / static_cast<double>(n) : 1.0;
    fig_.pores = net_->pore_count();
    fig_.throats = net_->throat_count();
    fig_.air_pores = static_cast<std::size_t>(std::count_if(
        pore_state_.begin(), pore_state_.end(), [](pnm::PoreState x) { return !pnm::holds_water(x); }));
    fig_.trapped_water_pores = static_cast<std::size_t>(
        std::count(pore_state_.begin(), pore_state_.end(), pnm::PoreState::trapped_water));
    fig_.hidden_spheres = net_->hidden_sphere_count;
    ++fig_.network_builds;
    fig_.last_build_seconds = timer.seconds();
    fig_.network_seconds += fig_.last_build_seconds;
}

bool CapillaryCoupling::needs_update(const dem::System& s, double axial_strain) const {
    if (!built_) return true;
    if (!(opt_.suction > 0.0)) return false; // nothing depends on the geometry
    if (std::abs(axial_strain - strain_at_build_) > opt_.update_strain) return true;
    if (s.particles.size() != build_ids_.size()) return true;
    const double limit2 = std::pow(opt_.update_displacement * r_min_, 2);
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
        const auto it = std::lower_bound(build_ids_.begin(), build_ids_.end(), s.particles.id[p]);
        if (it == build_ids_.end() || *it != s.particles.id[p]) return true;
        const Vec3& x0 = build_positions_[static_cast<std::size_t>(it - build_ids_.begin())];
        if ((s.particles.position[p] - x0).squaredNorm() > limit2) return true;
    }
    return false;
}

bool CapillaryCoupling::maybe_update(dem::System& s, const pnm::Specimen& outline,
                                     double axial_strain) {
    if (!needs_update(s, axial_strain)) return false;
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
        std::memcpy(&v, s_.data() + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    template <class T> std::vector<T> get_vector() {
        const auto n = get<std::uint64_t>();
        if (n > (s_.size() - at_) / sizeof(T)) fail();
        std::vector<T> v(static_cast<std::size_t>(n));
        std::memcpy(static_cast<void*>(v.data()), s_.data() + at_, v.size() * sizeof(T));
        at_ += v.size() * sizeof(T);
        return v;
    }
    bool done() const { return at_ == s_.size(); }
    [[noreturn]] static void fail() {
        throw InputError("coupling: the saved coupling state is truncated or malformed");
    }

  private:
    void need(std::size_t n) const {
        if (s_.size() - at_ < n) fail();
    }
    const std::string& s_;
    std::size_t at_ = 0;
};

constexpr std::uint32_t state_magic = 0x43504c31; // "CPL1"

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
    return b.out;
}

void CapillaryCoupling::load_state(const std::string& bytes) {
    Unbytes u(bytes);
    if (u.get<std::uint32_t>() != state_magic) Unbytes::fail();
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
    if (!u.done() || build_positions_.size() != build_ids_.size()) Unbytes::fail();
    net_.reset();
    map_.reset();
    pore_state_.clear();
    throat_invaded_.clear();
}

} // namespace dempnm::coupling
