// Local damping and its affine reference (IntegratorParams::damping_strain_rate): damping acts on
// the velocity relative to v_ref(x) = L ∘ (x − x0). A sphere that moves with the affine field
// under a constant force is not damped at all; without the reference the same sphere loses the
// fraction α of its driving force (Cundall: F − α |F| sign(v)); a zero rate is the plain
// velocity, bit for bit.
#include "dempnm/dem/system.hpp"

#include "test_packings.hpp"

#include <gtest/gtest.h>

using dempnm::Vec3;
using namespace dempnm::dem;

namespace {

/// One free sphere at z = 1 mm moving at v_z = 2 mm/s under gravity −g (no contacts).
System falling(double alpha) {
    System s;
    dempnm::test::use_soft_material(s);
    s.particles.add(Vec3(0.0, 0.0, 1e-3), 1e-4, 2650.0, 0);
    s.particles.velocity[0] = Vec3(0.0, 0.0, -2e-3);
    s.integrator.gravity = Vec3(0.0, 0.0, -9.81);
    s.integrator.local_damping = alpha;
    s.integrator.fixed_timestep = 1e-6;
    return s;
}

} // namespace

TEST(Damping, WithoutReferenceTheMeanMotionIsDamped) {
    System s = falling(0.7);
    s.run(1);
    // v and F both downward: the force is reduced to (1 − α) m g.
    EXPECT_NEAR(s.particles.velocity[0].z(), -2e-3 - 0.3 * 9.81 * 1e-6, 1e-15);
}

TEST(Damping, MotionWithTheAffineFieldIsNotDamped) {
    System s = falling(0.7);
    // The affine field through the sphere: v_z = −2 mm/s at z = 1 mm (L_z = −2 /s, origin 0).
    s.integrator.damping_strain_rate = Vec3(0.0, 0.0, -2.0);
    s.run(1);
    EXPECT_NEAR(s.particles.velocity[0].z(), -2e-3 - 9.81 * 1e-6, 1e-15);
}

TEST(Damping, ZeroRateIsThePlainVelocityBitForBit) {
    System a = falling(0.7), b = falling(0.7);
    b.integrator.damping_origin = Vec3(1.0, 2.0, 3.0); // no effect without a rate
    a.run(50);
    b.run(50);
    EXPECT_EQ(a.particles.position[0], b.particles.position[0]);
    EXPECT_EQ(a.particles.velocity[0], b.particles.velocity[0]);
}
