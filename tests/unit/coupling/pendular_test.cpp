// Pendular bridges under suction control (issue 16, pore-pressure model item 4): the toroidal law
// against its closed forms and invariants, and the bridge of two spheres in a drained region
// through the force hook (forms at contact only, holds below rupture, breaks at the predicted gap,
// re-forms only at contact; its state survives neighbour rebuilds, re-sorts and a save/load).
#include "dempnm/core/error.hpp"
#include "dempnm/coupling/pendular.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/dem/system.hpp"

#include "../dem/test_packings.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace dempnm;
using coupling::BridgeFluid;

namespace {

constexpr double gamma_w = 0.0728;

BridgeFluid fluid(double s, double theta = 0.0) {
    BridgeFluid f;
    f.suction = s;
    f.surface_tension = gamma_w;
    f.contact_angle = theta;
    return f;
}

/// The brief's closed form at contact for equal spheres and θ = 0 (model-brief §3.2), solved
/// here by plain bisection in φ: r1 = R(1−cosφ)/cosφ, r2 = R tanφ − r1, s = γ(1/r1 − 1/r2).
double contact_force_closed_form(double R, double s) {
    auto suction = [&](double phi) {
        const double r1 = R * (1.0 - std::cos(phi)) / std::cos(phi);
        const double r2 = R * std::tan(phi) - r1;
        return gamma_w * (1.0 / r1 - 1.0 / r2);
    };
    double lo = 1e-9, hi = 0.5 * pi - 1e-9; // s decreases with φ at contact
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (suction(mid) > s ? lo : hi) = mid;
    }
    const double phi = 0.5 * (lo + hi);
    const double r1 = R * (1.0 - std::cos(phi)) / std::cos(phi);
    const double r2 = R * std::tan(phi) - r1;
    return 2.0 * pi * gamma_w * r2 + pi * r2 * r2 * s;
}

} // namespace

TEST(PendularLaw, DerjaguinRadius) {
    EXPECT_DOUBLE_EQ(coupling::bridge_radius(2.0, 2.0), 2.0);
    EXPECT_DOUBLE_EQ(coupling::bridge_radius(1.0, 3.0), 1.5);
}

TEST(PendularLaw, ContactForceTendsToTwoPiGammaRAtLargeSuction) {
    const double R = 1e-5;
    double previous_error = 1.0;
    for (double s_star : {1e2, 1e3, 1e4, 1e5}) {
        const double s = s_star * gamma_w / R;
        const auto b = coupling::toroidal_bridge(R, 0.0, fluid(s));
        ASSERT_TRUE(b.exists);
        const double error = std::abs(b.force / (2.0 * pi * gamma_w * R) - 1.0);
        EXPECT_LT(error, previous_error) << "s* = " << s_star << ": approaches the limit";
        previous_error = error;
        // The same root as the brief's equal-sphere closed form.
        EXPECT_NEAR(b.force, contact_force_closed_form(R, s), 1e-9 * b.force) << s_star;
    }
    EXPECT_LT(previous_error, 0.01) << "within 1 % of 2 pi gamma R at s R/gamma = 1e5";
    // With a contact angle the limit is 2 pi gamma R cos(theta).
    const double theta = 0.3;
    const auto b = coupling::toroidal_bridge(R, 0.0, fluid(1e5 * gamma_w / R, theta));
    EXPECT_NEAR(b.force, 2.0 * pi * gamma_w * R * std::cos(theta), 0.01 * 2.0 * pi * gamma_w * R);
}

TEST(PendularLaw, RootSatisfiesLaplaceOnTheStableBranch) {
    const double R = 1e-5;
    for (double theta : {0.0, 0.2, 0.6})
        for (double s : {5e3, 4e4, 1e5, 1e6}) {
            const BridgeFluid f = fluid(s, theta);
            const auto c = coupling::toroidal_constants(R, f);
            ASSERT_GT(c.half_gap_rupture, 0.0);
            for (double frac : {0.0, 0.1, 0.5, 0.9, 0.999}) {
                const double a = frac * c.half_gap_rupture;
                const auto st = coupling::toroidal_bridge(c, a, f);
                ASSERT_TRUE(st.exists) << "s " << s << " a/a_c " << frac;
                const auto g = coupling::toroidal_geometry(R, a, st.phi, f);
                EXPECT_GT(g.r1, 0.0);
                EXPECT_GT(g.r2, 0.0);
                EXPECT_NEAR(g.laplace_suction, s, 1e-8 * s)
                    << "theta " << theta << " s " << s << " a/a_c " << frac;
                EXPECT_TRUE(std::isfinite(st.force));
                EXPECT_GT(st.force, 0.0);
                // Stable branch: ds/dφ < 0 at fixed gap, and the larger of the two roots.
                const double h = 1e-6 * st.phi;
                const double up = coupling::toroidal_geometry(R, a, st.phi + h, f).laplace_suction;
                const double down =
                    coupling::toroidal_geometry(R, a, st.phi - h, f).laplace_suction;
                EXPECT_LT(up, down) << "theta " << theta << " s " << s << " a/a_c " << frac;
                EXPECT_GE(st.phi, c.phi_rupture);
            }
        }
}

TEST(PendularLaw, RuptureHalfGapIsTheLargestOverTheFillingAngle) {
    // a(φ) sampled densely never exceeds the rupture half gap found by the search (a(φ) is
    // unimodal), and the largest suction at the rupture gap is the prescribed one.
    const double R = 1e-5;
    for (double theta : {0.0, 0.4})
        for (double s : {2e3, 4e4, 1e6}) {
            const BridgeFluid f = fluid(s, theta);
            const auto c = coupling::toroidal_constants(R, f);
            double best = 0.0;
            const double top = 0.5 * pi - theta;
            for (int q = 1; q < 20000; ++q)
                best = std::max(best, coupling::toroidal_half_gap(R, top * q / 20000.0, f));
            EXPECT_GE(c.half_gap_rupture, best * (1.0 - 1e-12)) << s;
            EXPECT_LT(c.half_gap_rupture, best * (1.0 + 1e-3)) << s;
            EXPECT_NEAR(coupling::toroidal_max_suction(R, c.half_gap_rupture, f), s, 1e-6 * s);
        }
}

TEST(PendularLaw, LargestSuctionFallsWithGapAndNoBridgeBeyondRupture) {
    const double R = 1e-5;
    const BridgeFluid f = fluid(4e4);
    double previous = std::numeric_limits<double>::infinity();
    for (double a : {1e-9, 1e-8, 1e-7, 3e-7, 1e-6, 3e-6}) {
        const double smax = coupling::toroidal_max_suction(R, a, f);
        EXPECT_LT(smax, previous) << "a " << a;
        previous = smax;
    }
    const auto c = coupling::toroidal_constants(R, f);
    EXPECT_TRUE(coupling::toroidal_bridge(c, c.half_gap_rupture * (1.0 - 1e-9), f).exists);
    EXPECT_FALSE(coupling::toroidal_bridge(c, c.half_gap_rupture * (1.0 + 1e-9), f).exists);
    EXPECT_EQ(coupling::toroidal_bridge(c, 2.0 * c.half_gap_rupture, f).force, 0.0);
    // The rupture gap shrinks as the suction rises (a smaller bridge).
    EXPECT_LT(coupling::toroidal_constants(R, fluid(1e5)).half_gap_rupture, c.half_gap_rupture);
}

TEST(PendularLaw, ForceFallsWithGap) {
    const double R = 1e-5;
    for (double s : {5e3, 4e4, 1e6}) {
        const BridgeFluid f = fluid(s);
        const auto c = coupling::toroidal_constants(R, f);
        double previous = coupling::toroidal_bridge(c, 0.0, f).force;
        EXPECT_EQ(previous, c.force_contact);
        for (int q = 1; q <= 50; ++q) {
            const auto st = coupling::toroidal_bridge(c, c.half_gap_rupture * q / 50.0, f);
            ASSERT_TRUE(st.exists);
            EXPECT_LT(st.force, previous) << "s " << s << " step " << q;
            previous = st.force;
        }
    }
}

// --- Two spheres in a drained region, through the hook ------------------------------------------

namespace {

constexpr double radius = 1e-5;

/// Two fixed spheres (ids 11 and 4, in that DEM order) on the x axis with surface gap `gap`.
dem::System two_spheres(double gap) {
    dem::System s;
    test::use_soft_material(s);
    s.particles.add(Vec3(0.0, 0.0, 0.0), radius, 2650.0, 11);
    s.particles.add(Vec3(2.0 * radius + gap, 0.0, 0.0), radius, 2650.0, 4);
    s.particles.fixed.assign(2, 1);
    s.integrator.fixed_timestep = 1e-9;
    s.neighbours.skin = 0.5 * radius;
    return s;
}

dem::PairValueTable edge(double beta) {
    dem::PairValueTable t;
    t.key.push_back(dem::PairValueTable::key_of(11, 4));
    t.value.push_back(beta);
    return t;
}

/// Place the second sphere at surface gap `gap` (negative: overlap), rebuild the list, one step.
void place(dem::System& s, double gap) {
    s.particles.position[1] = Vec3(2.0 * radius + gap, 0.0, 0.0);
    s.list_valid = false;
    s.run(1);
}

double bridge_force(const dem::System& s) {
    return s.pairs.size() == 1 ? s.pairs.capillary_force(0) : 0.0;
}

} // namespace

TEST(PendularBridges, FormAtContactHoldBelowRuptureBreakAtTheGap) {
    const BridgeFluid f = fluid(4e4);
    const auto c = coupling::toroidal_constants(radius, f);
    const double rupture = 2.0 * c.half_gap_rupture;
    ASSERT_LT(rupture, 0.5 * radius) << "the test's skin must reach the rupture gap";
    dem::System s = two_spheres(0.5 * rupture);
    coupling::PendularBridges bridges;
    bridges.attach(s, f);
    bridges.set_edges(edge(0.0)); // drained edge
    s.run(1);
    EXPECT_EQ(bridge_force(s), 0.0) << "a drained pair apart: no bridge (forms at contact only)";
    EXPECT_EQ(bridges.figures().bridges, 0u);

    place(s, -1e-3 * radius);
    EXPECT_EQ(bridges.figures().bridges, 1u);
    EXPECT_EQ(bridge_force(s), c.force_contact);
    // The force on i points towards j, and is in the pair's total force.
    EXPECT_GT(s.pairs.force[0].x() + s.pairs.overlap[0] * s.pairs.normal_stiffness[0], 0.0);

    for (double frac : {0.2, 0.6, 0.99}) {
        place(s, frac * rupture);
        EXPECT_EQ(bridges.figures().bridges, 1u) << frac;
        const double expected = coupling::toroidal_bridge(c, 0.5 * frac * rupture, f).force;
        EXPECT_NEAR(bridge_force(s), expected, 1e-12 * expected) << frac;
        EXPECT_NEAR(s.pairs.force[0].x(), expected, 1e-12 * expected) << "apart: bridge only";
    }
    place(s, 1.01 * rupture);
    EXPECT_EQ(bridges.figures().bridges, 0u) << "beyond the rupture gap";
    EXPECT_EQ(bridges.figures().ruptured, 1u);
    EXPECT_EQ(bridge_force(s), 0.0);
    place(s, 0.5 * rupture);
    EXPECT_EQ(bridge_force(s), 0.0) << "no re-forming until contact";
    place(s, -1e-4 * radius);
    EXPECT_EQ(bridges.figures().bridges, 1u) << "re-formed at contact";
    EXPECT_EQ(bridges.figures().formed, 2u);

    // The edge holds water again: the water model acts, the bridge ends.
    bridges.set_edges(edge(0.3));
    s.run(1);
    EXPECT_EQ(bridges.figures().bridges, 0u);
    EXPECT_EQ(bridges.figures().rewetted, 1u);
    EXPECT_EQ(bridge_force(s), 0.0);
    // A wet edge at contact: no bridge.
    place(s, -2e-4 * radius);
    EXPECT_EQ(bridges.figures().bridges, 0u);
}

TEST(PendularBridges, RuptureGapMatchesTheLawForUnequalSpheres) {
    // R1 = r, R2 = 3r: the law's radius is 1.5 r; pulled apart in small steps the bridge breaks
    // at 2 a_c(1.5 r).
    const BridgeFluid f = fluid(2e4);
    dem::System s;
    test::use_soft_material(s);
    s.particles.add(Vec3(0, 0, 0), radius, 2650.0, 0);
    s.particles.add(Vec3(4.0 * radius - 1e-8, 0, 0), 3.0 * radius, 2650.0, 1);
    s.particles.fixed.assign(2, 1);
    s.integrator.fixed_timestep = 1e-9;
    s.neighbours.skin = 0.5 * radius;
    coupling::PendularBridges bridges;
    bridges.attach(s, f);
    dem::PairValueTable t;
    t.key.push_back(dem::PairValueTable::key_of(0, 1));
    t.value.push_back(0.0);
    bridges.set_edges(t);
    s.run(1);
    ASSERT_EQ(bridges.figures().bridges, 1u);
    const double rupture = 2.0 * coupling::toroidal_constants(1.5 * radius, f).half_gap_rupture;
    double broke_at = -1.0;
    for (int q = 1; q <= 200 && broke_at < 0.0; ++q) {
        const double gap = rupture * q / 100.0;
        s.particles.position[1] = Vec3(4.0 * radius + gap, 0, 0);
        s.run(1); // the list follows by itself (displacement against the skin)
        if (bridges.figures().bridges == 0)
            broke_at = gap;
    }
    // Held at 0.99 of the rupture gap; broken at the rupture gap (to round-off in the
    // positions) or the next step.
    EXPECT_GE(broke_at, rupture * (1.0 - 1e-9));
    EXPECT_LE(broke_at, rupture * 1.01 * (1.0 + 1e-9));
}

TEST(PendularBridges, StateSurvivesResortsRebuildsAndSaveLoad) {
    // A compressed random packing in a box, every pair pendular: bridges form at the contacts.
    // A re-sort every rebuild does not lose them; a save/load into a fresh hook and a copy of the
    // System continues bit for bit.
    auto make = [] {
        dem::System s;
        test::use_soft_material(s);
        s.contact.youngs_modulus = 1e8;
        s.wall_contact.normal_stiffness = dem::pair_normal_stiffness(1e8, radius, radius);
        const Vec3 lo(0, 0, 0), hi(1e-4, 1e-4, 1e-4);
        test::add_random_packing(s, 60, lo, hi, 0.8 * radius, 1.2 * radius, 2650.0, 7);
        test::add_box_walls(s, lo, hi);
        s.neighbours.resort_interval = 1;
        auto& ps = s.particles;
        for (std::size_t p = 0; p < ps.size(); ++p) { // swell: contacts everywhere
            ps.radius[p] *= 1.3;
            ps.mass[p] = 2650.0 * 4.0 / 3.0 * pi * std::pow(ps.radius[p], 3);
            ps.inertia[p] = 0.4 * ps.mass[p] * ps.radius[p] * ps.radius[p];
        }
        return s;
    };
    dem::PairValueTable all_dry;
    for (std::int64_t a = 0; a < 60; ++a)
        for (std::int64_t b = a + 1; b < 60; ++b) {
            all_dry.key.push_back(dem::PairValueTable::key_of(a, b));
            all_dry.value.push_back(0.0);
        }
    const BridgeFluid f = fluid(4e4);
    dem::System a = make();
    coupling::PendularBridges ha;
    ha.attach(a, f);
    ha.set_edges(all_dry);
    a.run(300);
    ASSERT_GT(ha.figures().bridges, 10u);
    EXPECT_GT(a.rebuild_count, 3) << "the list (and the particle order) changed";
    EXPECT_GT(dem::capillary_stress(a, 1.0).trace(), 0.0) << "bridges are capillary stress";
    const std::string state = ha.save_state();
    dem::System b = a;
    b.clear_hooks();
    coupling::PendularBridges hb;
    hb.load_state(state);
    EXPECT_EQ(hb.bridge_keys(), ha.bridge_keys());
    hb.attach(b, f); // same fluid: the loaded bridges are kept
    EXPECT_EQ(hb.figures().bridges, ha.figures().bridges);
    a.run(300);
    b.run(300);
    EXPECT_TRUE(test::same_bits(a.particles.position, b.particles.position));
    EXPECT_TRUE(test::same_bits(a.pairs.capillary, b.pairs.capillary));
    EXPECT_EQ(ha.bridge_keys(), hb.bridge_keys());
    EXPECT_EQ(ha.save_state(), hb.save_state());
    EXPECT_THROW(hb.load_state(state.substr(0, state.size() - 3)), InputError);
    EXPECT_THROW(hb.load_state("junk"), InputError);
}
