// The walls of System: contacts of the particles with the plane and cylinder walls, the walls'
// resultant forces, and their motion (velocity or servo control).
#include "dempnm/dem/system.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::dem {

void System::compute_wall_contacts(Index p_first, Index p_last) {
    // The wall contacts of the particles [p_first, p_last), wall by wall (the order of the sum on
    // a particle that touches two walls). Candidate lists are sorted by particle, so the range is
    // a contiguous run of each list; a thread that owns a particle range is the only one that
    // writes those particles' external force and moment.
    const auto& pos = particles.position;
    const auto& vel = particles.velocity;
    const auto& omg = particles.angular_velocity;
    const auto& rad = particles.radius;
    const double kn = wall_contact.normal_stiffness;
    const LinearLaw law = wall_contact.law();
    const bool frictionless = wall_contact.frictionless();
    auto contact_one = [&](WallContacts& wc, std::size_t c, const Vec3& n, double overlap,
                           const Vec3& wall_velocity) {
        const std::size_t p = static_cast<std::size_t>(wc.particle[c]);
        if (overlap <= 0.0) {
            wc.shear[c].setZero();
            wc.force[c].setZero();
            wc.overlap[c] = 0.0;
            return;
        }
        if (frictionless) {
            // (WallContactParams::frictionless: the normal force alone, no moment)
            const Vec3 f = -(kn * overlap) * n;
            wc.shear[c].setZero();
            wc.force[c] = f;
            wc.overlap[c] = overlap;
            ext_force_[p] += f;
            return;
        }
        const Vec3 vrel = wall_velocity - (vel[p] + omg[p].cross(rad[p] * n));
        const ContactForce f = law.force(kn, n, overlap, vrel, dt, wc.shear[c]);
        wc.shear[c] = f.shear;
        wc.force[c] = f.force;
        wc.overlap[c] = overlap;
        ext_force_[p] += f.force;
        ext_torque_[p] += rad[p] * n.cross(f.shear);
    };
    auto run_of = [&](const WallContacts& wc) {
        const auto lo = std::lower_bound(wc.particle.begin(), wc.particle.end(), p_first);
        const auto hi = std::lower_bound(lo, wc.particle.end(), p_last);
        return std::pair<std::size_t, std::size_t>(
            static_cast<std::size_t>(lo - wc.particle.begin()),
            static_cast<std::size_t>(hi - wc.particle.begin()));
    };
    for (auto& w : planes) {
        auto& wc = w.contacts;
        const Vec3 n = -w.normal; // from the particle towards the wall
        const auto [c0, c1] = run_of(wc);
        for (std::size_t c = c0; c < c1; ++c) {
            const std::size_t p = static_cast<std::size_t>(wc.particle[c]);
            const double overlap = rad[p] - (pos[p] - w.point).dot(w.normal);
            contact_one(wc, c, n, overlap, w.velocity);
        }
    }
    for (auto& cy : cylinders) {
        auto& wc = cy.contacts;
        const auto [c0, c1] = run_of(wc);
        for (std::size_t c = c0; c < c1; ++c) {
            const std::size_t p = static_cast<std::size_t>(wc.particle[c]);
            const Vec3 radial(pos[p].x() - cy.cx, pos[p].y() - cy.cy, 0.0);
            const double rho = radial.norm();
            const Vec3 n = rho > 0.0 ? Vec3(radial / rho) : Vec3(Vec3::UnitX());
            const double overlap = rho + rad[p] - cy.radius;
            contact_one(wc, c, n, overlap, cy.radial_velocity * n);
        }
    }
}

void System::wall_resultants() {
    // Each wall's resultant, contact count and stiffness (for its servo), in candidate order.
    const double kn = wall_contact.normal_stiffness;
    for (auto& w : planes) {
        const auto& wc = w.contacts;
        Vec3 total = Vec3::Zero();
        double fn = 0.0;
        int count = 0;
        for (std::size_t c = 0; c < wc.particle.size(); ++c) {
            if (wc.overlap[c] <= 0.0)
                continue;
            total -= wc.force[c];
            fn += kn * wc.overlap[c];
            ++count;
        }
        w.force = total;
        w.normal_force = fn;
        w.contact_count = count;
        w.stiffness = kn * count;
    }
    for (auto& cy : cylinders) {
        const auto& wc = cy.contacts;
        double fn = 0.0;
        int count = 0;
        for (std::size_t c = 0; c < wc.particle.size(); ++c) {
            if (wc.overlap[c] <= 0.0)
                continue;
            fn += kn * wc.overlap[c];
            ++count;
        }
        cy.radial_force = fn;
        cy.contact_count = count;
        cy.stiffness = kn * count;
    }
}

void System::update_walls() {
    const double kn = wall_contact.normal_stiffness;
    for (auto& w : planes) {
        if (w.control == WallControl::servo) {
            // v = G (F_target − F_contact) along the inward normal, G = α/(K_c dt) (PFC wall
            // servo).
            // The water pulls the wall inward with fluid_tension · area: the contacts must carry
            // the net target plus that pull.
            const double target = (w.servo.target_stress + w.fluid_tension) * w.area;
            const double gain = w.servo.gain / (std::max(w.stiffness, kn) * dt);
            const double v =
                w.servo_feed_velocity +
                std::clamp(gain * (target - w.normal_force), -w.servo.max_speed, w.servo.max_speed);
            w.velocity = v * w.normal;
        }
        w.point += dt * w.velocity;
        w.displacement_since_build += dt * w.velocity;
    }
    for (auto& c : cylinders) {
        if (c.control == WallControl::servo) {
            const double target = (c.servo.target_stress + c.fluid_tension) * c.area();
            const double gain = c.servo.gain / (std::max(c.stiffness, kn) * dt);
            c.radial_velocity =
                c.servo_feed_velocity -
                std::clamp(gain * (target - c.radial_force), -c.servo.max_speed, c.servo.max_speed);
        }
        c.radius += dt * c.radial_velocity;
    }
}

} // namespace dempnm::dem
