#include "dempnm/lab/boundary/membrane.hpp"

#include "dempnm/core/bytes.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/lab/boundary/roles.hpp"
#include "dempnm/pnm/network.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

namespace dempnm::lab {
namespace {

constexpr std::int64_t projected_key(std::int64_t vertex, int platen) {
    return -1 - (2 * vertex + platen);
}

template <class T> void put(std::string& out, const T& v) {
    put_bytes(out, v);
}

template <class T> T get(const std::string& in, std::size_t& at) {
    return get_bytes<T>(in, at, "membrane state");
}

} // namespace

void Membrane::attach(dem::System& s, std::size_t bottom, std::size_t top) {
    reattach(s, bottom, top);
    dem::CylinderWall c;
    if (has_mould(s)) { // keep the mould's axis: the specimen's axis
        c.cx = mould(s).cx;
        c.cy = mould(s).cy;
    }
    s.cylinders.clear();
    c.name = "failsafe";
    c.control = dem::WallControl::velocity;
    c.radius = 0.0; // placed at the first rebuild
    s.cylinders.push_back(c);
    s.list_valid = false;
    rebuild();
}

void Membrane::reattach(dem::System& s, std::size_t bottom, std::size_t top) {
    if (bottom >= s.planes.size() || top >= s.planes.size())
        throw InputError("membrane: platen index out of range");
    s_ = &s;
    bottom_ = bottom;
    top_ = top;
    s.add_hook(this);
    // The measures are valid before the first step: the saved state's forces, or forces at the
    // current positions.
    if (!facets_.empty() && !forces_loaded_)
        compute_forces(s.particles);
    forces_loaded_ = false;
}

void Membrane::place_failsafe() {
    auto& c = s_->cylinders.at(0);
    const auto& ps = s_->particles;
    double extent = 0.0, r_max = 0.0;
    for (std::size_t k = 0; k < ps.size(); ++k) {
        const double dx = ps.position[k].x() - c.cx, dy = ps.position[k].y() - c.cy;
        extent = std::max(extent, std::sqrt(dx * dx + dy * dy) + ps.radius[k]);
        r_max = std::max(r_max, ps.radius[k]);
    }
    c.radius = std::max(c.radius, extent + p_.failsafe_gap * r_max);
    c.radial_velocity = 0.0;
    c.height = s_->planes[top_].point.z() - s_->planes[bottom_].point.z();
}

void Membrane::rebuild() {
    const auto& ps = s_->particles;
    const std::size_t n = ps.size();
    if (n < 4)
        throw NumericalError("membrane: fewer than 4 particles");
    pnm::Specimen sp;
    sp.shape = pnm::SpecimenShape::cylinder;
    sp.axis = 2;
    double cx = 0.0, cy = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        cx += ps.position[k].x();
        cy += ps.position[k].y();
    }
    cx /= static_cast<double>(n);
    cy /= static_cast<double>(n);
    sp.centre = {cx, cy};
    double rc = 0.0;
    double zlo = s_->planes[bottom_].point.z(), zhi = s_->planes[top_].point.z();
    for (std::size_t k = 0; k < n; ++k) {
        rc = std::max(rc, sp.radial_distance(ps.position[k]));
        zlo = std::min(zlo, ps.position[k].z());
        zhi = std::max(zhi, ps.position[k].z());
    }
    sp.radius = rc * (1.0 + 1e-12);
    sp.axial_min = zlo;
    sp.axial_max = zhi;
    pnm::NetworkOptions opt;
    opt.lateral_alpha = p_.lateral_alpha;
    std::vector<std::array<Index, 3>> tri;
    try {
        tri = pnm::lateral_surface(ps.position, ps.radius, sp, opt);
    } catch (const InputError& e) {
        throw NumericalError(std::string("membrane: cannot build the lateral surface: ") +
                             e.what());
    }
    // Vertices in ascending particle index (deterministic).
    std::vector<Index> local(n, -1);
    std::vector<std::size_t> used;
    for (const auto& f : tri)
        for (Index v : f)
            if (v >= 0 && local[static_cast<std::size_t>(v)] < 0) {
                local[static_cast<std::size_t>(v)] = 0;
                used.push_back(static_cast<std::size_t>(v));
            }
    std::sort(used.begin(), used.end());
    vertex_id_.resize(used.size());
    vertex_index_.resize(used.size());
    vertex_at_build_.resize(used.size());
    double rsum = 0.0;
    for (std::size_t k = 0; k < used.size(); ++k) {
        local[used[k]] = static_cast<Index>(k);
        vertex_index_[k] = used[k];
        vertex_id_[k] = ps.id[used[k]];
        vertex_at_build_[k] = ps.position[used[k]];
        rsum += ps.radius[used[k]];
    }
    mean_radius_ = used.empty() ? 0.0 : rsum / static_cast<double>(used.size());
    facets_.clear();
    for (const auto& f : tri) {
        Facet m;
        int wall_at = -1;
        for (int c = 0; c < 3; ++c)
            if (f[c] < 0)
                wall_at = c;
        if (wall_at < 0) {
            m.n = 3;
            for (int c = 0; c < 3; ++c)
                m.corner[c] = local[static_cast<std::size_t>(f[c])];
        } else {
            // (a, b, W) in cyclic order → the quad (a, b, P(b), P(a)).
            const Index a = f[(wall_at + 1) % 3], b = f[(wall_at + 2) % 3];
            const int w = pnm::wall_of_vertex(f[wall_at]);
            const int platen = w == pnm::bottom_wall(2) ? 0 : 1;
            m.n = 4;
            m.corner = {local[static_cast<std::size_t>(a)], local[static_cast<std::size_t>(b)],
                        projected_key(local[static_cast<std::size_t>(b)], platen),
                        projected_key(local[static_cast<std::size_t>(a)], platen)};
        }
        facets_.push_back(m);
    }
    build_edges();
    resolve();
    max_open_edges_ = std::max(max_open_edges_, open_edges_);
    vertex_force_.assign(vertex_id_.size(), Vec3::Zero());
    ++rebuilds_;
    built_at_step_ = s_->step_count;
    refresh_scale();
    place_failsafe();
    // The forces of the new topology at the current positions, so that a measure taken before
    // the next step (after_chunk, then the driver's row) sees the membrane's load (the step
    // recomputes them: the dynamics do not depend on this).
    compute_forces(ps);
}

void Membrane::puncture(std::size_t k) {
    if (k >= vertex_id_.size())
        throw InputError("membrane: puncture of vertex " + std::to_string(k) + ", expected < " +
                         std::to_string(vertex_id_.size()));
    const auto vk = static_cast<std::int64_t>(k);
    std::erase_if(facets_, [vk](const Facet& m) {
        for (int c = 0; c < m.n; ++c) {
            const std::int64_t key = m.corner[c];
            if ((key >= 0 ? key : (-1 - key) / 2) == vk)
                return true;
        }
        return false;
    });
    build_edges();
    resolve();
    max_open_edges_ = std::max(max_open_edges_, open_edges_);
    refresh_scale();
    compute_forces(s_->particles);
}

void Membrane::build_edges() {
    // Directed edges (u, v) of every facet; an interior edge appears once in each direction.
    std::map<std::pair<std::int64_t, std::int64_t>, std::vector<std::uint32_t>> directed;
    for (std::size_t f = 0; f < facets_.size(); ++f) {
        const Facet& m = facets_[f];
        for (int c = 0; c < m.n; ++c)
            directed[{m.corner[c], m.corner[(c + 1) % m.n]}].push_back(
                static_cast<std::uint32_t>(f));
    }
    edges_.clear();
    open_edges_ = 0;
    for (const auto& [uv, fs] : directed) {
        const auto [u, v] = uv;
        if (u < 0 && v < 0)
            continue; // on a platen: the surface ends there
        const auto back = directed.find({v, u});
        if (fs.size() != 1 || back == directed.end() || back->second.size() != 1) {
            ++open_edges_;
            continue;
        }
        if (std::make_pair(u, v) < std::make_pair(v, u))
            edges_.push_back({u, v, fs[0], back->second[0]});
    }
}

void Membrane::resolve() {
    resolved_.resize(facets_.size());
    for (std::size_t f = 0; f < facets_.size(); ++f) {
        const Facet& m = facets_[f];
        Resolved& r = resolved_[f];
        r.n = m.n;
        for (int c = 0; c < m.n; ++c) {
            const std::int64_t key = m.corner[c];
            const std::int64_t code = key >= 0 ? 0 : -1 - key;
            const auto v = static_cast<std::size_t>(key >= 0 ? key : code / 2);
            r.vertex[c] = static_cast<std::uint32_t>(v);
            r.particle[c] = static_cast<std::uint32_t>(vertex_index_[v]);
            r.platen[c] = static_cast<std::int8_t>(key >= 0 ? -1 : code % 2);
        }
    }
}

void Membrane::refresh_scale() {
    const MembraneGeometry g = geometry();
    scale_ = g.centre_area > 0.0 ? g.area / g.centre_area : 1.0;
}

void Membrane::remap(const dem::ParticleStore& ps) {
    bool ok = true;
    for (std::size_t k = 0; k < vertex_id_.size() && ok; ++k)
        ok = vertex_index_[k] < ps.size() && ps.id[vertex_index_[k]] == vertex_id_[k];
    if (ok)
        return;
    std::unordered_map<std::int64_t, std::size_t> where;
    where.reserve(ps.size());
    for (std::size_t k = 0; k < ps.size(); ++k)
        where[ps.id[k]] = k;
    for (std::size_t k = 0; k < vertex_id_.size(); ++k) {
        const auto it = where.find(vertex_id_[k]);
        if (it == where.end())
            throw NumericalError("membrane: particle id " + std::to_string(vertex_id_[k]) +
                                 " is gone");
        vertex_index_[k] = it->second;
    }
    resolve();
}

Vec3 Membrane::corner(std::int64_t key, const dem::ParticleStore& ps) const {
    if (key >= 0)
        return ps.position[vertex_index_[static_cast<std::size_t>(key)]];
    const std::int64_t code = -1 - key;
    Vec3 x = ps.position[vertex_index_[static_cast<std::size_t>(code / 2)]];
    x.z() = s_->planes[code % 2 == 0 ? bottom_ : top_].point.z();
    return x;
}

Vec3 Membrane::facet_area_vector(const Facet& f, const dem::ParticleStore& ps) const {
    const Vec3 a = corner(f.corner[0], ps), b = corner(f.corner[1], ps),
               c = corner(f.corner[2], ps);
    if (f.n == 3)
        return 0.5 * (b - a).cross(c - a);
    const Vec3 d = corner(f.corner[3], ps);
    return 0.5 * (c - a).cross(d - b); // vector area of the quad (a, b, c, d)
}

bool Membrane::after_chunk() {
    const auto& c = s_->cylinders.at(0);
    for (std::size_t k = 0; k < c.contacts.particle.size(); ++k)
        if (c.contacts.overlap[k] > 0.0)
            escaped_.insert(s_->particles.id[static_cast<std::size_t>(c.contacts.particle[k])]);
    remap(s_->particles);
    bool due = p_.rebuild_interval > 0 && s_->step_count - built_at_step_ >= p_.rebuild_interval;
    if (!due && p_.rebuild_displacement > 0.0) {
        const double lim2 = std::pow(p_.rebuild_displacement * mean_radius_, 2);
        for (std::size_t k = 0; k < vertex_id_.size() && !due; ++k)
            due = (s_->particles.position[vertex_index_[k]] - vertex_at_build_[k]).squaredNorm() >
                  lim2;
    }
    if (due) {
        // A rebuild wraps the surface around every particle again: catch the escapes first.
        for (std::int64_t id : particles_outside())
            escaped_.insert(id);
        rebuild();
    } else {
        refresh_scale();
    }
    return due;
}

std::vector<std::vector<Vec3>> Membrane::facet_polygons() const {
    std::vector<std::vector<Vec3>> out;
    out.reserve(facets_.size());
    for (const Facet& m : facets_) {
        std::vector<Vec3> poly;
        for (int c = 0; c < m.n; ++c)
            poly.push_back(corner(m.corner[c], s_->particles));
        out.push_back(std::move(poly));
    }
    return out;
}

std::string Membrane::save_state() const {
    std::string b;
    // Version 6: the fluid tension, its gain and its gradient, then the last step's vertex
    // forces and the pressure they were computed with, which the measures between two steps
    // read (lateral_stress, love_weber_moment): a state loaded before any step measures as the
    // one saved. Versions 2 (no water), 3 (the tension alone), 4 (with its gain) and 5 (with its
    // gradient) are still read; their forces are zero until the next step.
    put(b, std::uint32_t{6});
    put(b, p_.pressure);
    put(b, static_cast<std::uint64_t>(vertex_id_.size()));
    for (std::size_t k = 0; k < vertex_id_.size(); ++k) {
        put(b, vertex_id_[k]);
        put(b, static_cast<std::uint64_t>(vertex_index_[k]));
        for (int c = 0; c < 3; ++c)
            put(b, vertex_at_build_[k][c]);
    }
    put(b, static_cast<std::uint64_t>(facets_.size()));
    for (const Facet& m : facets_) {
        put(b, static_cast<std::int32_t>(m.n));
        for (int c = 0; c < 4; ++c)
            put(b, m.corner[c]);
    }
    put(b, mean_radius_);
    put(b, static_cast<std::uint64_t>(max_open_edges_));
    put(b, rebuilds_);
    put(b, built_at_step_);
    put(b, static_cast<std::uint64_t>(escaped_.size()));
    for (std::int64_t id : escaped_)
        put(b, id);
    put(b, scale_);
    put(b, fluid_tension_);
    put(b, fluid_gain_);
    put(b, fluid_gradient_[0]);
    put(b, fluid_gradient_[1]);
    put(b, force_pressure_);
    put(b, static_cast<std::uint64_t>(vertex_force_.size()));
    for (const Vec3& f : vertex_force_)
        for (int c = 0; c < 3; ++c)
            put(b, f[c]);
    return b;
}

void Membrane::load_state(const std::string& b) {
    std::size_t at = 0;
    const auto version = get<std::uint32_t>(b, at);
    if (version < 2 || version > 6)
        throw InputError("membrane state: unknown version " + std::to_string(version) +
                         " (expected 2 to 6)");
    p_.pressure = get<double>(b, at);
    const auto nv = get<std::uint64_t>(b, at);
    vertex_id_.resize(nv);
    vertex_index_.resize(nv);
    vertex_at_build_.resize(nv);
    for (std::size_t k = 0; k < nv; ++k) {
        vertex_id_[k] = get<std::int64_t>(b, at);
        vertex_index_[k] = get<std::uint64_t>(b, at);
        for (int c = 0; c < 3; ++c)
            vertex_at_build_[k][c] = get<double>(b, at);
    }
    const auto nf = get<std::uint64_t>(b, at);
    facets_.resize(nf);
    for (Facet& m : facets_) {
        m.n = get<std::int32_t>(b, at);
        for (int c = 0; c < 4; ++c)
            m.corner[c] = get<std::int64_t>(b, at);
        if (m.n != 3 && m.n != 4)
            throw InputError("membrane state: a facet with " + std::to_string(m.n) + " corners");
        for (int c = 0; c < m.n; ++c) {
            const std::int64_t v = m.corner[c] >= 0 ? m.corner[c] : (-1 - m.corner[c]) / 2;
            if (v >= static_cast<std::int64_t>(nv))
                throw InputError("membrane state: a facet corner beyond the vertices");
        }
    }
    mean_radius_ = get<double>(b, at);
    max_open_edges_ = get<std::uint64_t>(b, at);
    rebuilds_ = get<std::int64_t>(b, at);
    built_at_step_ = get<std::int64_t>(b, at);
    const auto ne = get<std::uint64_t>(b, at);
    escaped_.clear();
    for (std::size_t k = 0; k < ne; ++k)
        escaped_.insert(get<std::int64_t>(b, at));
    scale_ = get<double>(b, at);
    fluid_tension_ = version >= 3 ? get<double>(b, at) : 0.0;
    fluid_gain_ = version >= 4 ? get<double>(b, at) : 1.0;
    fluid_gradient_ = {0.0, 0.0};
    if (version >= 5) {
        fluid_gradient_[0] = get<double>(b, at);
        fluid_gradient_[1] = get<double>(b, at);
    }
    vertex_force_.assign(nv, Vec3::Zero());
    force_pressure_ = 0.0;
    forces_loaded_ = version >= 6;
    if (version >= 6) {
        force_pressure_ = get<double>(b, at);
        if (get<std::uint64_t>(b, at) != nv)
            throw InputError("membrane state: the vertex forces do not match the vertices");
        for (Vec3& f : vertex_force_)
            for (int c = 0; c < 3; ++c)
                f[c] = get<double>(b, at);
    }
    if (at != b.size())
        throw InputError("membrane state: " + std::to_string(b.size() - at) + " trailing bytes");
    build_edges();
    resolve();
}

} // namespace dempnm::lab
