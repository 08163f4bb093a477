// Free collisions and the timestep (model-brief §4.3–4.4): an undamped head-on collision keeps the
// kinetic energy and exchanges the velocities of equal spheres; a free cloud conserves momentum;
// the automatic timestep is stable and scales as √(density_scale).
#include "dempnm/dem/measure.hpp"
#include "dempnm/dem/system.hpp"

#include "test_packings.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

using dempnm::pi;
using dempnm::Vec3;
using namespace dempnm::dem;

namespace {

constexpr double density = 2650.0;

double mass_of(double r) {
    return density * 4.0 / 3.0 * pi * r * r * r;
}

struct HeadOn {
    double energy_error; ///< (KE_after − KE_before)/KE_before
    Vec3 v_a, v_b;       ///< velocities after separation
    Vec3 w_a, w_b;       ///< angular velocities after separation
    double v;            ///< initial speed of a
};

/// Sphere a at speed v towards sphere b at rest, equal radii, no damping, with friction; the
/// timestep is `omega_dt` / ω with ω = √(2 kn / m) the frequency of the contact oscillation.
HeadOn head_on(double omega_dt) {
    System s;
    const double r = 1e-3, v = 0.1;
    s.contact.youngs_modulus = 1e6;
    s.contact.friction = 0.5;
    s.integrator.local_damping = 0.0;
    s.neighbours.resort_interval = 0;
    s.particles.add(Vec3::Zero(), r, density, 0);
    s.particles.add(Vec3(2.0 * r + 1e-6, 0.0, 0.0), r, density, 1);
    s.particles.velocity[0] = Vec3(v, 0.0, 0.0);
    const double kn = pair_normal_stiffness(s.contact.youngs_modulus, r, r);
    const double omega = std::sqrt(2.0 * kn / mass_of(r));
    s.integrator.fixed_timestep = omega_dt / omega;
    const double before = kinetic_energy(s);
    // Approach, contact (half a period, π/ω), and well past the separation.
    const auto steps = static_cast<std::int64_t>((1e-6 / v * omega + 2.0 * pi) / omega_dt);
    bool touched = false;
    for (std::int64_t k = 0; k < steps; ++k) {
        s.step();
        touched = touched || s.pairs.in_contact(0);
    }
    EXPECT_TRUE(touched);
    EXPECT_FALSE(s.pairs.in_contact(0));
    EXPECT_GT(s.particles.position[1].x() - s.particles.position[0].x(), 2.0 * r);
    return {(kinetic_energy(s) - before) / before,
            s.particles.velocity[0],
            s.particles.velocity[1],
            s.particles.angular_velocity[0],
            s.particles.angular_velocity[1],
            v};
}

TEST(Collision, ElasticHeadOnKeepsEnergyAndExchangesVelocities) {
    // Leap-frog is exact in free flight and conserves a modified energy during the contact; the
    // force switches on and off between steps, which leaves a relative energy error of order
    // (ω dt)², so the error must be below (ω dt)² and shrink with dt.
    for (double omega_dt : {1e-3, 4e-3}) {
        const HeadOn h = head_on(omega_dt);
        EXPECT_LT(std::abs(h.energy_error), omega_dt * omega_dt) << "omega dt " << omega_dt;
        // Momentum is kept to rounding (equal and opposite forces on equal masses), so with the
        // energy kept the velocities are exchanged: v_a ≈ −ε v/2.
        EXPECT_LT(std::abs(h.v_a.x()), omega_dt * omega_dt * h.v);
        EXPECT_NEAR(h.v_b.x(), h.v, omega_dt * omega_dt * h.v);
        EXPECT_NEAR(h.v_a.x() + h.v_b.x(), h.v, 1e-14 * h.v);
        EXPECT_EQ(h.v_a.y(), 0.0);
        EXPECT_EQ(h.v_a.z(), 0.0);
        EXPECT_EQ(h.w_a, Vec3::Zero()); // head on: no shear, no spin despite friction
        EXPECT_EQ(h.w_b, Vec3::Zero());
    }
}

TEST(Collision, FreeCloudConservesMomentum) {
    System s;
    s.contact.youngs_modulus = 1e6;
    s.contact.friction = 0.5;
    s.integrator.local_damping = 0.0; // local damping is not momentum conserving
    s.neighbours.resort_interval = 3; // re-sorting must not matter
    const Vec3 lo(0.0, 0.0, 0.0), hi(1e-2, 1e-2, 1e-2);
    dempnm::test::add_random_packing(s, 60, lo, hi, 0.6e-3, 1.2e-3, density, 11);
    dempnm::Rng rng(5);
    const Vec3 mid = 0.5 * (lo + hi);
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
        // Converging on the centre, plus a random part: many collisions.
        s.particles.velocity[p] =
            -8.0 * (s.particles.position[p] - mid) +
            Vec3(rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02));
        s.particles.angular_velocity[p] =
            Vec3(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
    }
    const Vec3 p0 = total_momentum(s);
    double scale = 0.0; // Σ m |v|: the size of the rounding errors
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        scale += s.particles.mass[p] * s.particles.velocity[p].norm();
    std::size_t contacts = 0;
    for (int k = 0; k < 1500; ++k) {
        s.step();
        contacts += count_contacts(s).particle_contacts;
    }
    EXPECT_GT(contacts, 300u); // contact-steps: many collisions happened
    EXPECT_GT(s.rebuild_count, 2);
    EXPECT_LT((total_momentum(s) - p0).norm(), 1e-12 * scale);
}

/// A free sphere resting on a fixed sphere under gravity, started away from equilibrium: it
/// oscillates without leaving the contact.
System sphere_on_sphere(double tangential_speed) {
    System s;
    const double r = 1e-3;
    s.contact.youngs_modulus = 1e6;
    s.contact.friction = 0.5;
    s.integrator.local_damping = 0.0;
    s.integrator.gravity = Vec3(0.0, 0.0, -9.81);
    s.neighbours.resort_interval = 0;
    const double kn = pair_normal_stiffness(s.contact.youngs_modulus, r, r);
    const double rest = mass_of(r) * 9.81 / kn; // static overlap
    s.particles.add(Vec3::Zero(), r, density, 0);
    s.particles.add(Vec3(0.0, 0.0, 2.0 * r - 1.5 * rest), r, density, 1);
    s.particles.fixed[0] = 1;
    s.particles.velocity[1] = Vec3(tangential_speed, 0.0, 0.0);
    return s;
}

TEST(Timestep, AutomaticTimestepIsBelowTheStabilityLimit) {
    System s = sphere_on_sphere(0.0);
    s.step(); // computes the automatic dt from the contact
    const double r = 1e-3, m = mass_of(r);
    const double kn = pair_normal_stiffness(s.contact.youngs_modulus, r, r);
    const double ks = kn / s.contact.stiffness_ratio;
    // Leap-frog is stable for ω dt < 2. Highest modes: the normal one √(kn/m), the tangential one
    // with rolling √(ks (1 + m r²/I)/m) = √(3.5 ks/m), and for two free spheres twice that ω².
    const double omega_max = std::max(std::sqrt(2.0 * kn / m), std::sqrt(2.0 * 3.5 * ks / m));
    EXPECT_GT(s.dt, 0.0);
    EXPECT_LT(s.dt * omega_max, 2.0);
    // model-brief §0: sqrt(m_min/kn) = 1.9e-9 s for R = 5.85 µm, ρ = 2710, E* = 70 GPa.
    const double rb = 5.85e-6;
    const double mb = 2710.0 * 4.0 / 3.0 * pi * rb * rb * rb;
    EXPECT_NEAR(std::sqrt(mb / pair_normal_stiffness(70e9, rb, rb)), 1.9e-9, 0.05e-9);
}

TEST(Timestep, NormalOscillationKeepsLeapFrogEnergy) {
    // For a linear oscillator leap-frog conserves H = ½ m v_{n+½}² + ½ k u_n u_{n+1} exactly
    // (u: displacement from equilibrium), and H is positive definite only when ω dt < 2: a
    // constant H at the automatic dt means a stable, non-growing oscillation.
    System s = sphere_on_sphere(0.0);
    const double r = 1e-3, m = mass_of(r);
    const double kn = pair_normal_stiffness(s.contact.youngs_modulus, r, r);
    const double rest = m * 9.81 / kn;
    auto u = [&](const System& sys) { // overlap − static overlap
        return 2.0 * r - sys.particles.position[1].z() - rest;
    };
    double h0 = 0.0, max_rel = 0.0, min_u = 1.0, max_u = -1.0;
    for (int k = 0; k < 3000; ++k) {
        const double u_n = u(s);
        s.step();
        ASSERT_TRUE(s.pairs.in_contact(0)) << "the sphere left the contact at step " << k;
        const double u_n1 = u(s);
        const double v = s.particles.velocity[1].z();
        const double h = 0.5 * m * v * v + 0.5 * kn * u_n * u_n1;
        if (k == 0)
            h0 = h;
        max_rel = std::max(max_rel, std::abs(h - h0) / h0);
        min_u = std::min(min_u, u_n1);
        max_u = std::max(max_u, u_n1);
    }
    EXPECT_GT(s.dt * std::sqrt(kn / m), 0.1); // a coarse step, near the automatic limit
    EXPECT_LT(max_rel, 1e-6);
    EXPECT_LT(min_u, -0.4 * rest); // it really oscillates (amplitude 0.5 × rest)
    EXPECT_GT(max_u, 0.4 * rest);
}

/// A free sphere squeezed between two fixed spheres (no gravity), pushed sideways and up: the
/// normal, tangential and rotational modes all oscillate and both contacts stay closed. Returns
/// the largest oscillation energy (kinetic + springs − the static squeeze energy kn δ0²; the
/// linear terms of the two normal springs cancel) over the last third of the run divided by that
/// over the first third; infinity if a contact opened.
double sandwich_energy_growth(double dt_factor) {
    System s;
    const double r = 1e-3, squeeze = 1e-5;
    s.contact.youngs_modulus = 1e6;
    // No slip: Coulomb sliding would bound the energy of an unstable mode and hide it.
    s.contact.friction = 100.0;
    s.integrator.local_damping = 0.0;
    s.neighbours.resort_interval = 0;
    s.particles.add(Vec3::Zero(), r, density, 0);
    s.particles.add(Vec3(0.0, 0.0, 2.0 * r - squeeze), r, density, 1);
    s.particles.add(Vec3(0.0, 0.0, 4.0 * r - 2.0 * squeeze), r, density, 2);
    s.particles.fixed = {1, 0, 1};
    s.particles.velocity[1] = Vec3(0.01, 0.005, 0.02);
    // Spin as well: by symmetry translation alone never excites the rotational mode, which is
    // the stiffest one here (I θ'' = −2 ks r² θ, ω² = 5 ks/m).
    s.particles.angular_velocity[1] = Vec3(3.0, -2.0, 5.0);
    s.step(); // automatic dt from the two contacts
    if (dt_factor != 1.0)
        s.integrator.fixed_timestep = dt_factor * s.dt;
    const double kn = pair_normal_stiffness(s.contact.youngs_modulus, r, r);
    const double ks = kn / s.contact.stiffness_ratio;
    const int steps = 3000;
    double first = 0.0, last = 0.0;
    for (int k = 0; k < steps; ++k) {
        s.step();
        double e = kinetic_energy(s) - kn * squeeze * squeeze;
        for (std::size_t q = 0; q < s.pairs.size(); ++q) {
            if (!s.pairs.in_contact(q))
                return std::numeric_limits<double>::infinity();
            e += 0.5 * kn * s.pairs.overlap[q] * s.pairs.overlap[q] +
                 0.5 * s.pairs.shear[q].squaredNorm() / ks;
        }
        if (k < steps / 3)
            first = std::max(first, e);
        if (k >= 2 * steps / 3)
            last = std::max(last, e);
    }
    return last / first;
}

TEST(Timestep, SqueezedSphereOscillationDoesNotGrow) {
    // The staggered-velocity energy scatters by O((ω dt)²) about a constant; growth would be
    // exponential. A factor 1.5 separates the two.
    const double stable = sandwich_energy_growth(1.0);
    EXPECT_LT(stable, 1.5);
    EXPECT_GT(stable, 0.5); // and it is not damped either
    // Control: beyond the leap-frog limit (ω dt > 2, here 3 × the automatic step) it does grow.
    EXPECT_GT(sandwich_energy_growth(3.0), 10.0);
}

TEST(Timestep, ScalesWithSquareRootOfDensityScale) {
    System s = sphere_on_sphere(0.0);
    s.step();
    const double dt1 = s.critical_timestep();
    s.integrator.density_scale = 4.0;
    EXPECT_EQ(s.critical_timestep(), 2.0 * dt1); // √ of an exact factor 4
    s.integrator.density_scale = 2.0;
    EXPECT_NEAR(s.critical_timestep(), std::sqrt(2.0) * dt1, 1e-15 * dt1);
    s.integrator.density_scale = 100.0;
    EXPECT_NEAR(s.critical_timestep(), 10.0 * dt1, 1e-14 * dt1);
}

} // namespace
