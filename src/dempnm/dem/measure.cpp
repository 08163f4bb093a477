#include "dempnm/dem/measure.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::dem {
namespace {

// Volume of the part of a sphere of radius r whose centre is at signed distance t above a plane that
// lies below the plane (the cap cut off): V = π h² (3r − h)/3 with h = r − t, for |t| < r.
double volume_below(double r, double t) {
    if (t >= r) return 0.0;
    if (t <= -r) return 4.0 / 3.0 * pi * r * r * r;
    const double h = r - t;
    return pi * h * h * (3.0 * r - h) / 3.0;
}

/// Σ over pairs of (force part on i) ⊗ (x_j − x_i), with the part chosen by `part(k, l)`.
template <class Part> Mat3 pair_sum(const System& s, Part part) {
    Mat3 sigma = Mat3::Zero();
    const auto& pos = s.particles.position;
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        if (!s.pairs.in_contact(k) && s.pairs.capillary_force(k) == 0.0) continue;
        const Vec3 l = pos[static_cast<std::size_t>(s.pairs.j[k])] - pos[static_cast<std::size_t>(s.pairs.i[k])];
        sigma += part(k, l) * l.transpose();
    }
    return sigma;
}

/// The capillary force on i of pair k with branch vector l: F_cap n, n = l/|l|.
Vec3 capillary_on_i(const System& s, std::size_t k, const Vec3& l) {
    const double c = s.pairs.capillary_force(k);
    return c == 0.0 ? Vec3(Vec3::Zero()) : Vec3(c / l.norm() * l);
}

/// Σ over wall contacts of force ⊗ (contact point − centre).
Mat3 wall_sum(const System& s) {
    Mat3 sigma = Mat3::Zero();
    const auto& pos = s.particles.position;
    {
        for (const auto& w : s.planes)
            for (std::size_t c = 0; c < w.contacts.particle.size(); ++c) {
                if (w.contacts.overlap[c] <= 0.0) continue;
                const std::size_t p = static_cast<std::size_t>(w.contacts.particle[c]);
                // The contact point lies on the wall plane, r − δ from the centre.
                const Vec3 lever = -(s.particles.radius[p] - w.contacts.overlap[c]) * w.normal;
                sigma += w.contacts.force[c] * lever.transpose();
            }
        for (const auto& cy : s.cylinders)
            for (std::size_t c = 0; c < cy.contacts.particle.size(); ++c) {
                if (cy.contacts.overlap[c] <= 0.0) continue;
                const std::size_t p = static_cast<std::size_t>(cy.contacts.particle[c]);
                Vec3 radial(pos[p].x() - cy.cx, pos[p].y() - cy.cy, 0.0);
                radial.normalize();
                sigma += cy.contacts.force[c] *
                         ((s.particles.radius[p] - cy.contacts.overlap[c]) * radial).transpose();
            }
    }
    return sigma;
}

} // namespace

Mat3 love_weber_stress(const System& s, double volume, bool include_walls) {
    Mat3 sigma = pair_sum(s, [&](std::size_t k, const Vec3&) { return s.pairs.force[k]; });
    if (include_walls) sigma += wall_sum(s);
    return sigma / volume;
}

Mat3 capillary_stress(const System& s, double volume) {
    if (s.pairs.capillary.empty()) return Mat3::Zero();
    return pair_sum(s, [&](std::size_t k, const Vec3& l) { return capillary_on_i(s, k, l); }) /
           volume;
}

Mat3 contact_stress(const System& s, double volume, bool include_walls) {
    Mat3 sigma = pair_sum(s, [&](std::size_t k, const Vec3& l) {
        return Vec3(s.pairs.force[k] - capillary_on_i(s, k, l));
    });
    if (include_walls) sigma += wall_sum(s);
    return sigma / volume;
}

Mat3 pair_stress(const System& s, const std::vector<Vec3>& pair_force, double volume) {
    Mat3 sigma = Mat3::Zero();
    const auto& pos = s.particles.position;
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        if (pair_force[k].squaredNorm() == 0.0) continue;
        const Vec3 l = pos[static_cast<std::size_t>(s.pairs.j[k])] - pos[static_cast<std::size_t>(s.pairs.i[k])];
        sigma += pair_force[k] * l.transpose();
    }
    return sigma / volume;
}

ContactCounts count_contacts(const System& s) {
    const std::size_t n = s.particles.size();
    std::vector<int> z(n, 0);
    ContactCounts c;
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        if (s.pairs.capillary_force(k) > 0.0) ++c.capillary_pairs;
        if (!s.pairs.in_contact(k)) continue;
        ++c.particle_contacts;
        ++z[static_cast<std::size_t>(s.pairs.i[k])];
        ++z[static_cast<std::size_t>(s.pairs.j[k])];
    }
    auto walls = [&](const WallContacts& wc) {
        for (std::size_t q = 0; q < wc.particle.size(); ++q)
            if (wc.overlap[q] > 0.0) {
                ++c.wall_contacts;
                ++z[static_cast<std::size_t>(wc.particle[q])];
            }
    };
    for (const auto& w : s.planes) walls(w.contacts);
    for (const auto& cy : s.cylinders) walls(cy.contacts);
    std::size_t n0 = 0, n1 = 0;
    for (int v : z) {
        n0 += v == 0;
        n1 += v == 1;
    }
    c.rattlers = n0 + n1;
    c.coordination = n ? 2.0 * static_cast<double>(c.particle_contacts) / static_cast<double>(n) : 0.0;
    const double denom = static_cast<double>(n) - static_cast<double>(n0 + n1);
    c.mechanical_coordination =
        denom > 0 ? (2.0 * static_cast<double>(c.particle_contacts) +
                     static_cast<double>(c.wall_contacts) - static_cast<double>(n1)) / denom
                  : 0.0;
    return c;
}

double unbalanced_force_ratio(const System& s) {
    double contact_sum = 0.0;
    std::size_t contacts = 0;
    for (std::size_t k = 0; k < s.pairs.size(); ++k)
        if (s.pairs.in_contact(k)) {
            contact_sum += s.pairs.force[k].norm();
            ++contacts;
        }
    auto walls = [&](const WallContacts& wc) {
        for (std::size_t q = 0; q < wc.particle.size(); ++q)
            if (wc.overlap[q] > 0.0) {
                contact_sum += wc.force[q].norm();
                ++contacts;
            }
    };
    for (const auto& w : s.planes) walls(w.contacts);
    for (const auto& cy : s.cylinders) walls(cy.contacts);
    if (contacts == 0 || contact_sum == 0.0) return 0.0;
    double body_sum = 0.0;
    std::size_t bodies = 0;
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
        if (s.particles.fixed[p]) continue;
        body_sum += s.particles.force[p].norm();
        ++bodies;
    }
    if (bodies == 0) return 0.0;
    return (body_sum / static_cast<double>(bodies)) / (contact_sum / static_cast<double>(contacts));
}

double kinetic_energy(const System& s) {
    double e = 0.0;
    const double f = s.integrator.density_scale;
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        e += 0.5 * f * (s.particles.mass[p] * s.particles.velocity[p].squaredNorm() +
                        s.particles.inertia[p] * s.particles.angular_velocity[p].squaredNorm());
    return e;
}

Vec3 total_momentum(const System& s) {
    Vec3 m = Vec3::Zero();
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        m += s.integrator.density_scale * s.particles.mass[p] * s.particles.velocity[p];
    return m;
}

double solid_volume_in_slab(const System& s, const Vec3& axis, double lo, double hi) {
    double v = 0.0;
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
        const double r = s.particles.radius[p];
        const double x = s.particles.position[p].dot(axis);
        // inside = whole − below lo − above hi
        v += 4.0 / 3.0 * pi * r * r * r - volume_below(r, x - lo) - volume_below(r, hi - x);
    }
    return v;
}

double solid_volume_in_box(const System& s, const Vec3& lo, const Vec3& hi) {
    double v = 0.0;
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
        const double r = s.particles.radius[p];
        const Vec3& x = s.particles.position[p];
        double vp = 4.0 / 3.0 * pi * r * r * r;
        for (int d = 0; d < 3; ++d) {
            vp -= volume_below(r, x[d] - lo[d]);
            vp -= volume_below(r, hi[d] - x[d]);
        }
        v += std::max(vp, 0.0);
    }
    return v;
}

} // namespace dempnm::dem
