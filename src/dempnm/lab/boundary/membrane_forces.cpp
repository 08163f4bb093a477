#include "dempnm/lab/boundary/membrane.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::lab {

MembraneGeometry Membrane::shape(const dem::ParticleStore& ps, std::vector<Vec3>* areas) const {
    MembraneGeometry g;
    if (areas)
        areas->resize(facets_.size());
    std::vector<Vec3> local_areas;
    std::vector<Vec3>& av = areas ? *areas : local_areas;
    if (!areas)
        av.resize(facets_.size());
    for (std::size_t f = 0; f < facets_.size(); ++f) {
        const Facet& m = facets_[f];
        const Vec3 s = facet_area_vector(m, ps);
        av[f] = s;
        g.centre_area += s.norm();
        // ∫ F·n dA with F = (x, y, 0)/2 over each triangle (a quad as (a,b,c) + (a,c,d)).
        const Vec3 a = corner(m.corner[0], ps), b = corner(m.corner[1], ps),
                   c = corner(m.corner[2], ps);
        const auto flux = [](const Vec3& p, const Vec3& q, const Vec3& r) {
            const Vec3 sv = 0.5 * (q - p).cross(r - p);
            const Vec3 centroid = (p + q + r) / 3.0;
            return 0.5 * (sv.x() * centroid.x() + sv.y() * centroid.y());
        };
        g.centre_volume += flux(a, b, c);
        if (m.n == 4)
            g.centre_volume += flux(a, c, corner(m.corner[3], ps));
    }
    for (const Edge& e : edges_) {
        const Vec3 u = corner(e.u, ps), v = corner(e.v, ps);
        const Vec3 n1 = av[e.f1].normalized(), n2 = av[e.f2].normalized();
        const Vec3 dir = v - u;
        const double len = dir.norm();
        if (!(len > 0.0) || !n1.allFinite() || !n2.allFinite())
            continue;
        const double theta = std::atan2(n1.cross(n2).dot(dir / len), n1.dot(n2));
        g.mean_curvature += 0.5 * len * theta;
    }
    g.offset = p_.radius_offset ? mean_radius_ : 0.0;
    const double d = g.offset;
    g.area = g.centre_area + 2.0 * g.mean_curvature * d;
    g.volume = g.centre_volume + g.centre_area * d + g.mean_curvature * d * d;
    return g;
}

MembraneGeometry Membrane::geometry() const {
    return shape(s_->particles, nullptr);
}

double Membrane::platen_area(int which) const {
    const auto& ps = s_->particles;
    const auto on_platen = [&](std::int64_t key) { return key < 0 && (-1 - key) % 2 == which; };
    double twice_area = 0.0, perimeter = 0.0;
    bool first = true;
    Vec3 origin = Vec3::Zero(); // shoelace about a point of the rim (no cancellation)
    for (const Facet& f : facets_) {
        for (int c = 0; c < f.n; ++c) {
            const std::int64_t u = f.corner[c], v = f.corner[(c + 1) % f.n];
            if (!on_platen(u) || !on_platen(v))
                continue;
            const Vec3 p = corner(u, ps), q = corner(v, ps);
            if (first) {
                origin = p;
                first = false;
            }
            const Vec3 a = p - origin, b = q - origin;
            twice_area += a.x() * b.y() - a.y() * b.x();
            perimeter += std::hypot(b.x() - a.x(), b.y() - a.y());
        }
    }
    const double d = p_.radius_offset ? mean_radius_ : 0.0;
    return 0.5 * std::abs(twice_area) + perimeter * d + pi * d * d;
}

void Membrane::add_particle_forces(std::span<Vec3> force, std::span<Vec3> /*torque*/,
                                   std::size_t first, std::size_t last) const {
    // In vertex order, as one pass over all particles would add them.
    for (std::size_t k = 0; k < vertex_force_.size(); ++k) {
        const std::size_t p = vertex_index_[k];
        if (p >= first && p < last)
            force[p] += vertex_force_[k];
    }
}

void Membrane::compute_forces(const dem::ParticleStore& ps) {
    remap(ps);
    // Per step: the facets' area vectors only, from resolved_ (particle indices and platen
    // projections), in one pass. The offset factor A_d / A = (A + 2 M d) / A changes slowly and
    // is refreshed between chunks (refresh_scale: after_chunk, rebuild), so the step has no
    // square root; this loop is the membrane's whole cost per step.
    const double z_platen[2] = {s_->planes[bottom_].point.z(), s_->planes[top_].point.z()};
    const Vec3* x = ps.position.data();
    const auto at = [&](const Resolved& r, int c) {
        Vec3 q = x[r.particle[c]];
        if (r.platen[c] >= 0)
            q.z() = z_platen[r.platen[c]];
        return q;
    };
    force_pressure_ = p_.pressure + fluid_gain_ * fluid_tension_;
    const double p = force_pressure_ * scale_;
    const bool gradient = fluid_gradient_[0] != 0.0 || fluid_gradient_[1] != 0.0;
    const double ax = s_->cylinders.at(0).cx, ay = s_->cylinders.at(0).cy;
    // With water at partial saturation the pull varies over the mantle as T + g · (x − a)
    // (balance_fluid_resultant): the facet's pressure at its centroid (only then computed).
    const auto gradient_pressure = [&](const Vec3& centroid) {
        return scale_ * (fluid_gradient_[0] * (centroid.x() - ax) +
                         fluid_gradient_[1] * (centroid.y() - ay));
    };
    std::fill(vertex_force_.begin(), vertex_force_.end(), Vec3::Zero());
    for (const Resolved& r : resolved_) {
        const Vec3 a = at(r, 0), b = at(r, 1), c = at(r, 2);
        // Vector area: triangle ½ (b − a) × (c − a), quad (a, b, c, d) ½ (c − a) × (d − b).
        if (r.n == 3) {
            const double pk = gradient ? p + gradient_pressure((a + b + c) / 3.0) : p;
            const double tri = -pk / 6.0; // ½ of the cross product, over 3 corners
            const Vec3 share = tri * (b - a).cross(c - a);
            vertex_force_[r.vertex[0]] += share;
            vertex_force_[r.vertex[1]] += share;
            vertex_force_[r.vertex[2]] += share;
        } else {
            const Vec3 d = at(r, 3);
            const double pk = gradient ? p + gradient_pressure(0.25 * (a + b + c + d)) : p;
            const double quad = -pk / 4.0; // ½ of the cross product, over 2 corners
            const Vec3 share = quad * (c - a).cross(d - b);
            vertex_force_[r.vertex[0]] += share;
            vertex_force_[r.vertex[1]] += share;
        }
    }
}

void Membrane::balance_fluid_resultant() {
    fluid_gradient_ = {0.0, 0.0};
    const auto& ps = s_->particles;
    if (ps.fluid_force.empty())
        return;
    // The water's resultant on the particles across the axis (in particle order: deterministic).
    double fx = 0.0, fy = 0.0;
    for (const Vec3& f : ps.fluid_force) {
        fx += f.x();
        fy += f.y();
    }
    if (fx == 0.0 && fy == 0.0)
        return;
    // The pull g · (x − a) on the facets has the resultant −M g, M = scale Σ_k A_k ⊗ (c_k − a)
    // over the facets' vector areas A_k and centroids c_k (≈ V·I across the axis for a closed
    // round membrane, by the divergence theorem): M g = F cancels the particles' resultant F.
    remap(ps);
    const double ax = s_->cylinders.at(0).cx, ay = s_->cylinders.at(0).cy;
    double m[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
    for (const Facet& f : facets_) {
        const Vec3 area = facet_area_vector(f, ps);
        Vec3 centroid = Vec3::Zero();
        for (int c = 0; c < f.n; ++c)
            centroid += corner(f.corner[c], ps);
        centroid /= static_cast<double>(f.n);
        const double dx = centroid.x() - ax, dy = centroid.y() - ay;
        m[0][0] += scale_ * area.x() * dx;
        m[0][1] += scale_ * area.x() * dy;
        m[1][0] += scale_ * area.y() * dx;
        m[1][1] += scale_ * area.y() * dy;
    }
    const double det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    if (!(std::abs(det) > 0.0) || !std::isfinite(det))
        return;
    fluid_gradient_ = {(m[1][1] * fx - m[0][1] * fy) / det, (m[0][0] * fy - m[1][0] * fx) / det};
}

Mat3 Membrane::love_weber_moment() const {
    Mat3 m = Mat3::Zero();
    const auto& ps = s_->particles;
    for (std::size_t k = 0; k < vertex_force_.size(); ++k) {
        const Vec3& f = vertex_force_[k];
        const double fn = f.norm();
        if (!(fn > 0.0))
            continue;
        const std::size_t i = vertex_index_[k];
        const double r = vertex_index_[k] < ps.size() ? ps.radius[i] : 0.0;
        // Applied at the particle's surface: centre + r (−F̂), branch vector −r F̂.
        m += f * (-r / fn * f).transpose();
    }
    return m;
}

double Membrane::lateral_stress() const {
    const auto& ps = s_->particles;
    const auto& axis = s_->cylinders.at(0);
    double m = 0.0; // M_xx + M_yy
    for (std::size_t k = 0; k < vertex_force_.size(); ++k) {
        const Vec3& f = vertex_force_[k];
        const double fn = f.norm();
        if (!(fn > 0.0))
            continue;
        const std::size_t i = vertex_index_[k];
        const Vec3& x = ps.position[i];
        // Arm from the axis to the point of action on the particle's surface: x − a − r F̂.
        const double ax = x.x() - axis.cx - ps.radius[i] / fn * f.x();
        const double ay = x.y() - axis.cy - ps.radius[i] / fn * f.y();
        m += f.x() * ax + f.y() * ay;
    }
    const double v = geometry().volume;
    return v > 0.0 ? -0.5 * m / v : 0.0;
}

double Membrane::exerted_fraction() const {
    const double exerted = lateral_stress();
    return force_pressure_ > 0.0 && exerted > 0.0 ? exerted / force_pressure_ : 1.0;
}

double Membrane::total_force() const {
    double t = 0.0;
    for (const Vec3& f : vertex_force_)
        t += f.norm();
    return t;
}

} // namespace dempnm::lab
