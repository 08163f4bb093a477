// Measurements with closed forms: solid volume cut by planes, kinetic energy, contact counts.
#include "dempnm/dem/measure.hpp"
#include "dempnm/dem/system.hpp"

#include <gtest/gtest.h>

#include <cmath>

using dempnm::pi;
using dempnm::Vec3;
using namespace dempnm::dem;

namespace {

TEST(Measure, SolidVolumeCutsSphericalCaps) {
    System s;
    const double r = 2.0;
    s.particles.add(Vec3(0.0, 0.0, 0.0), r, 1.0, 0);
    const double whole = 4.0 / 3.0 * pi * r * r * r;
    EXPECT_NEAR(solid_volume_in_slab(s, Vec3::UnitZ(), -10.0, 10.0), whole, 1e-12 * whole);
    EXPECT_NEAR(solid_volume_in_slab(s, Vec3::UnitZ(), 0.0, 10.0), 0.5 * whole, 1e-12 * whole);
    // Cap of height h = r − t above a plane at distance t: π h² (3r − h)/3.
    const double t = 0.5, h = r - t;
    EXPECT_NEAR(solid_volume_in_slab(s, Vec3::UnitX(), t, 10.0), pi * h * h * (3 * r - h) / 3.0,
                1e-12 * whole);
    EXPECT_NEAR(solid_volume_in_box(s, Vec3(-5, -5, 0), Vec3(5, 5, 5)), 0.5 * whole, 1e-12 * whole);
    EXPECT_EQ(solid_volume_in_box(s, Vec3(3, 3, 3), Vec3(5, 5, 5)), 0.0);
}

TEST(Measure, KineticEnergyAndMomentumUseInertialMass) {
    System s;
    s.particles.add(Vec3::Zero(), 1e-3, 2000.0, 0);
    s.particles.velocity[0] = Vec3(3.0, 0.0, 4.0);
    s.particles.angular_velocity[0] = Vec3(0.0, 10.0, 0.0);
    s.integrator.density_scale = 3.0;
    const double m = s.particles.mass[0], i = 0.4 * m * 1e-6;
    EXPECT_NEAR(kinetic_energy(s), 3.0 * (0.5 * m * 25.0 + 0.5 * i * 100.0), 1e-15);
    EXPECT_LT((total_momentum(s) - 3.0 * m * Vec3(3.0, 0.0, 4.0)).norm(), 1e-15);
}

TEST(Measure, ContactCountsOfAChain) {
    // Three touching spheres in a row on a floor: 2 pair contacts, 3 wall contacts.
    System s;
    const double r = 1e-3, overlap = 1e-6;
    for (int k = 0; k < 3; ++k)
        s.particles.add(Vec3(k * (2 * r - overlap), 0.0, r - overlap), r, 2650.0, k);
    s.particles.fixed = {1, 1, 1};
    s.integrator.fixed_timestep = 1e-6;
    s.planes.push_back(PlaneWall{});
    s.step();
    const ContactCounts c = count_contacts(s);
    EXPECT_EQ(c.particle_contacts, 2u);
    EXPECT_EQ(c.wall_contacts, 3u);
    EXPECT_EQ(c.rattlers, 0u); // the end spheres have one sphere and the floor
    EXPECT_DOUBLE_EQ(c.coordination, 4.0 / 3.0);
    EXPECT_EQ(unbalanced_force_ratio(s), 0.0); // only fixed particles
}

} // namespace
