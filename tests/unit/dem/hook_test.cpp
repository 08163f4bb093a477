// The force hook and the attraction table: what a hook or an attraction row adds reaches the
// particles, whatever the thread count; a row of the same name replaces the one in the table.
#include "dempnm/dem/measure.hpp"
#include "dempnm/dem/system.hpp"

#include "test_packings.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <omp.h>
#include <stdexcept>

using dempnm::Vec3;
using namespace dempnm::dem;
using dempnm::test::same_bits;

namespace {

/// Weight as an external particle force.
struct Weight : ForceHook {
    Vec3 g{0.0, 0.0, -9.81};
    std::vector<Vec3> weight;
    void compute(const ParticleStore& ps) override {
        weight.resize(ps.size());
        for (std::size_t p = 0; p < ps.size(); ++p)
            weight[p] = ps.mass[p] * g;
    }
    void add_particle_forces(std::span<Vec3> force, std::span<Vec3>, std::size_t first,
                             std::size_t last) const override {
        for (std::size_t p = first; p < last; ++p)
            force[p] += weight[p];
    }
};

/// A second attraction law in a dozen lines: a constant pull between the two spheres of every
/// pair in contact, with a history column counting the steps each pair has been pulled.
struct ContactPull : AttractionLaw {
    double pull = 0.0;
    double* steps = nullptr;
    const char* name() const override { return "test_pull"; }
    bool active() const override { return pull > 0.0; }
    void begin_step(const ParticleStore&, PairList& pairs, std::int64_t, std::size_t) override {
        if (pairs.capillary.size() != pairs.size())
            pairs.capillary.assign(pairs.size(), 0.0);
        steps = pairs.history.column[pairs.history.require("test.steps", pairs.size())].data();
    }
    void apply(const ParticleStore& ps, PairList& pairs, std::size_t first, std::size_t last,
               std::size_t) override {
        for (std::size_t k = first; k < last; ++k) {
            pairs.capillary[k] = 0.0;
            if (!pairs.in_contact(k))
                continue;
            const Vec3 d = ps.position[static_cast<std::size_t>(pairs.j[k])] -
                           ps.position[static_cast<std::size_t>(pairs.i[k])];
            pairs.force[k] += pull * d.normalized();
            pairs.capillary[k] = pull;
            steps[k] += 1.0;
        }
    }
};

} // namespace

TEST(Hooks, ParticleForceActsLikeGravity) {
    // A free sphere: the hook's weight gives the same fall as the integrator's gravity.
    auto make = [] {
        System s;
        dempnm::test::use_soft_material(s);
        s.particles.add(Vec3(0.0, 0.0, 0.0), 1e-3, 2650.0, 0);
        s.integrator.local_damping = 0.0;
        s.integrator.fixed_timestep = 1e-4;
        return s;
    };
    System with_gravity = make();
    with_gravity.integrator.gravity = Vec3(0.0, 0.0, -9.81);
    System with_hook = make();
    Weight hook;
    with_hook.add_hook(&hook);
    with_gravity.run(500);
    with_hook.run(500);
    // Leap-frog from rest: z_n = −g dt² n (n + 1) / 2.
    const double expected = -9.81 * 1e-8 * 500.0 * 501.0 / 2.0;
    EXPECT_NEAR(with_hook.particles.position[0].z(), expected, 1e-9 * std::abs(expected));
    EXPECT_NEAR(with_hook.particles.position[0].z(), with_gravity.particles.position[0].z(), 1e-12);
}

TEST(Hooks, ThreadCountDoesNotChangeHookedResults) {
    const int saved = omp_get_max_threads();
    auto run = [](int threads) {
        omp_set_num_threads(threads);
        System s = dempnm::test::mould();
        s.neighbours.parallel_min_items = 0;
        s.integrator.gravity = Vec3::Zero();
        Weight hook;
        s.add_hook(&hook);
        ContactPull pull;
        pull.pull = 1e-6;
        s.add_attraction(&pull);
        s.run(200);
        s.clear_hooks();
        s.clear_attractions();
        return s;
    };
    const System one = run(1);
    for (int t : {2, 3}) {
        const System s = run(t);
        EXPECT_TRUE(same_bits(s.particles.position, one.particles.position)) << t << " threads";
        EXPECT_TRUE(same_bits(s.particles.force, one.particles.force)) << t << " threads";
        EXPECT_TRUE(same_bits(s.pairs.force, one.pairs.force)) << t << " threads";
        EXPECT_TRUE(same_bits(s.pairs.history.column[0], one.pairs.history.column[0]))
            << t << " threads";
    }
    omp_set_num_threads(saved);
}

/// A hook that fails: compute() throws, as the membrane does when a particle it holds is gone.
struct Failing : ForceHook {
    void compute(const ParticleStore&) override { throw std::runtime_error("hook failed"); }
    void add_particle_forces(std::span<Vec3>, std::span<Vec3>, std::size_t,
                             std::size_t) const override {}
};

TEST(Hooks, AHookThatThrowsEndsTheStepBeforeTheUpdateAndTheErrorReachesTheCaller) {
    const int saved = omp_get_max_threads();
    for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        System s = dempnm::test::mould();
        s.neighbours.parallel_min_items = 0;
        s.run(5);
        // Positions by stable id (the step may re-sort the particles before its forces).
        auto by_id = [](const ParticleStore& ps) {
            std::vector<Vec3> x(ps.size());
            for (std::size_t k = 0; k < ps.size(); ++k)
                x[static_cast<std::size_t>(ps.id[k])] = ps.position[k];
            return x;
        };
        const std::vector<Vec3> before = by_id(s.particles);
        const std::int64_t steps = s.step_count;
        Failing hook;
        s.add_hook(&hook);
        EXPECT_THROW(s.step(), std::runtime_error) << threads << " threads";
        EXPECT_TRUE(same_bits(by_id(s.particles), before)) << threads << " threads";
        EXPECT_EQ(s.step_count, steps);
        s.clear_hooks();
    }
    omp_set_num_threads(saved);
}

TEST(Attractions, ARowActsOnContactsCountsItsHistoryAndIsReplacedByName) {
    System s = dempnm::test::mould();
    s.integrator.gravity = Vec3::Zero();
    s.run(50);
    ContactPull a, b;
    a.pull = 1e-6;
    s.add_attraction(&a);
    s.run(1);
    double on = 0.0, force = 0.0;
    for (std::size_t k = 0; k < s.pairs.size(); ++k)
        if (s.pairs.in_contact(k)) {
            on += 1.0;
            force += s.pairs.capillary_force(k);
        }
    ASSERT_GT(on, 0.0);
    EXPECT_DOUBLE_EQ(force, on * 1e-6) << "the row's pull on every contact, in the channel";
    EXPECT_GT(dempnm::dem::capillary_stress(s, 1.0).trace(), 0.0) << "a tension";
    const auto& steps = s.pairs.history.column[0];
    EXPECT_EQ(*std::max_element(steps.begin(), steps.end()), 1.0);
    b.pull = 2e-6;
    s.add_attraction(&b); // same name: replaces a
    ASSERT_EQ(s.attractions().size(), 1u);
    EXPECT_EQ(s.attractions()[0], &b);
    s.run(1);
    EXPECT_EQ(*std::max_element(steps.begin(), steps.end()), 2.0) << "the history is the pairs'";
    b.pull = 0.0; // inactive: skipped
    s.run(1);
    EXPECT_EQ(*std::max_element(s.pairs.history.column[0].begin(), s.pairs.history.column[0].end()),
              2.0);
    s.clear_attractions();
}
