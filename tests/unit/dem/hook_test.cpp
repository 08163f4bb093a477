// The force hook: what a hook adds reaches the particles, whatever the thread count.
#include "dempnm/dem/system.hpp"

#include "test_packings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <omp.h>

using dempnm::Vec3;
using namespace dempnm::dem;
using dempnm::test::same_bits;

namespace {

/// Weight as an external particle force, and a pull between the two spheres of every pair in
/// contact (as a capillary bridge would add).
struct WeightAndPull : ForceHook {
    Vec3 g{0.0, 0.0, -9.81};
    double pull = 0.0;
    void add_particle_forces(const ParticleStore& ps, std::span<Vec3> force,
                             std::span<Vec3>) override {
        for (std::size_t p = 0; p < ps.size(); ++p)
            force[p] += ps.mass[p] * g;
    }
    void add_pair_forces(const ParticleStore& ps, PairList& pairs) override {
        for (std::size_t k = 0; k < pairs.size(); ++k) {
            if (!pairs.in_contact(k))
                continue;
            const Vec3 d = ps.position[static_cast<std::size_t>(pairs.j[k])] -
                           ps.position[static_cast<std::size_t>(pairs.i[k])];
            pairs.force[k] += pull * d.normalized();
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
    WeightAndPull hook;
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
        WeightAndPull hook;
        hook.pull = 1e-6;
        s.add_hook(&hook);
        s.run(200);
        s.clear_hooks();
        return s;
    };
    const System one = run(1);
    for (int t : {2, 3}) {
        const System s = run(t);
        EXPECT_TRUE(same_bits(s.particles.position, one.particles.position)) << t << " threads";
        EXPECT_TRUE(same_bits(s.particles.force, one.particles.force)) << t << " threads";
        EXPECT_TRUE(same_bits(s.pairs.force, one.pairs.force)) << t << " threads";
    }
    omp_set_num_threads(saved);
}
