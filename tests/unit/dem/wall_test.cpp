// Walls (model-brief §4.1, §4.5): a plane equals a sphere of infinite radius (LAMMPS #4141), and
// a servo wall reaches its target stress.
#include "dempnm/dem/measure.hpp"
#include "dempnm/dem/system.hpp"

#include "test_packings.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using dempnm::pi;
using dempnm::Vec3;
using namespace dempnm::dem;

namespace {

struct State {
    Vec3 force, torque, velocity, angular_velocity;
};

/// A sphere of radius r thrown obliquely at a surface z = 0 below it, with friction and spin:
/// either a PlaneWall or a fixed sphere of radius R whose top is at z = 0. The pair stiffness
/// pair_normal_stiffness(E, r, R) is made equal to the wall stiffness `kn` by the choice of E.
std::vector<State> oblique_impact(double big_radius_ratio, bool use_plane) {
    const double r = 1e-3, kn = 1.5e3, mu = 0.3, ratio = 1.5;
    const Vec3 v0(0.05, 0.02, -0.1);
    const Vec3 w0(0.0, 0.0, 30.0);
    const double gap = 1e-5;
    System s;
    s.integrator.local_damping = 0.0;
    s.neighbours.resort_interval = 0;
    s.wall_contact.normal_stiffness = kn;
    s.wall_contact.stiffness_ratio = ratio;
    s.wall_contact.friction = mu;
    const double big = big_radius_ratio * r;
    s.contact.youngs_modulus = kn * (r + big) / (pi * r * r); // kn = π r² E/(r + R)
    s.contact.stiffness_ratio = ratio;
    s.contact.friction = mu;
    // Start so that the first touch is at x = y = 0, where the sphere and the plane coincide.
    const double t_hit = gap / -v0.z();
    s.particles.add(Vec3(-v0.x() * t_hit, -v0.y() * t_hit, r + gap), r, 2650.0, 0);
    s.particles.velocity[0] = v0;
    s.particles.angular_velocity[0] = w0;
    if (use_plane) {
        PlaneWall floor;
        floor.name = "floor";
        s.planes.push_back(floor);
    } else {
        s.particles.add(Vec3(0.0, 0.0, -big), big, 2650.0, 1);
        s.particles.fixed[1] = 1;
    }
    const double m = s.particles.mass[0];
    const double omega = std::sqrt(kn / m);
    s.integrator.fixed_timestep = 1e-3 / omega;
    const int steps = static_cast<int>((t_hit * omega + 1.2 * pi) / 1e-3);
    std::vector<State> out;
    out.reserve(static_cast<std::size_t>(steps));
    bool touched = false;
    for (int k = 0; k < steps; ++k) {
        s.step();
        touched = touched || s.particles.force[0].squaredNorm() > 0.0;
        out.push_back({s.particles.force[0], s.particles.torque[0], s.particles.velocity[0],
                       s.particles.angular_velocity[0]});
    }
    EXPECT_TRUE(touched);
    EXPECT_GT(s.particles.velocity[0].z(), 0.0) << "the sphere bounced off";
    EXPECT_EQ(s.particles.force[0], Vec3::Zero()) << "and left the surface";
    return out;
}

/// Largest difference of the force and torque histories, relative to their largest values.
double history_difference(const std::vector<State>& a, const std::vector<State>& b) {
    double df = 0.0, dm = 0.0, fmax = 0.0, mmax = 0.0;
    for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
        df = std::max(df, (a[k].force - b[k].force).norm());
        dm = std::max(dm, (a[k].torque - b[k].torque).norm());
        fmax = std::max(fmax, b[k].force.norm());
        mmax = std::max(mmax, b[k].torque.norm());
    }
    return std::max(df / fmax, dm / mmax);
}

TEST(Walls, PlaneIsTheLargeSphereLimit) {
    const auto plane = oblique_impact(0.0, true);
    // Differences come from the curvature of the big sphere (tilt of the normal and drop of the
    // surface over the distance slid during contact), both ∝ 1/R: they must vanish as R grows.
    double previous = 0.0;
    for (double ratio : {1e2, 1e3, 1e4}) {
        const auto sphere = oblique_impact(ratio, false);
        ASSERT_EQ(sphere.size(), plane.size());
        const double d = history_difference(sphere, plane);
        if (previous > 0.0) {
            EXPECT_LT(d, 0.2 * previous) << "R/r = " << ratio;
        }
        previous = d;
    }
    EXPECT_LT(previous, 1e-4); // R = 1e4 r
    // The friction really acted: the sphere was spun up by the contact torque.
    EXPECT_GT(plane.back().angular_velocity.head<2>().norm(), 1.0);
}

TEST(Walls, PlaneWallForceAndStressBookkeeping) {
    // A fixed sphere pushed into a floor: wall force = −(force on the particle) = kn δ along −n.
    System s;
    const double r = 1e-3, kn = 2e3, overlap = 1e-5;
    s.wall_contact.normal_stiffness = kn;
    s.integrator.fixed_timestep = 1e-6;
    s.particles.add(Vec3(0.0, 0.0, r - overlap), r, 2650.0, 0);
    s.particles.fixed[0] = 1;
    PlaneWall floor;
    floor.area = 2e-4;
    s.planes.push_back(floor);
    s.step();
    const auto& w = s.planes[0];
    EXPECT_EQ(w.contact_count, 1);
    EXPECT_NEAR(w.normal_force, kn * overlap, 1e-9 * kn * overlap);
    EXPECT_NEAR(w.force.z(), -kn * overlap, 1e-9 * kn * overlap);
    EXPECT_NEAR(s.particles.force[0].z(), kn * overlap, 1e-9 * kn * overlap);
    EXPECT_DOUBLE_EQ(w.stress(), w.normal_force / w.area);
    EXPECT_EQ(w.stiffness, kn);
}

TEST(Walls, ServoPlaneReachesTargetStress) {
    // 120 spheres in a box, no gravity; the top wall is a servo that compresses them against the
    // other five fixed walls. Converged = within 2% of the target while the packing is
    // quasi-static (unbalanced force ratio < 3e-3), for 200 consecutive steps.
    System s;
    const Vec3 lo(0.0, 0.0, 0.0), hi(12e-3, 12e-3, 12e-3);
    dempnm::test::use_soft_material(s, 0.3);
    dempnm::test::add_random_packing(s, 120, lo, hi, 0.8e-3, 1.2e-3, 2650.0, 3);
    dempnm::test::add_box_walls(s, lo, hi);
    // Overlaps δ ≈ 1e-2 r: a contact force kn δ on each (2r)² of wall.
    const double r = 1e-3;
    const double target = s.wall_contact.normal_stiffness * 1e-2 * r / (4.0 * r * r);
    auto& top = s.planes[5];
    top.control = WallControl::servo;
    top.servo.target_stress = target;
    top.servo.max_speed = 0.1;
    int inside = 0, k = 0;
    for (; k < 15000 && inside < 200; ++k) {
        s.step();
        const bool near = std::abs(s.planes[5].stress() - target) < 0.02 * target;
        inside = near && unbalanced_force_ratio(s) < 3e-3 ? inside + 1 : 0;
    }
    EXPECT_EQ(inside, 200) << "after " << k << " steps the top stress is " << s.planes[5].stress()
                           << ", target " << target;
    EXPECT_GT(s.planes[5].point.z(), lo.z());
    // Frictionless side walls and no gravity: the floor carries the same force (statics).
    EXPECT_NEAR(s.planes[4].stress(), target, 0.02 * target);
    EXPECT_GT(s.planes[5].contact_count, 3);
}

TEST(Walls, ServoCylinderReachesTargetStress) {
    // 100 spheres in a mould between a fixed floor and lid, no gravity; the cylinder is a servo
    // that squeezes them radially. Same convergence rule as for the plane.
    System s;
    const double radius = 6e-3, height = 12e-3;
    dempnm::test::use_soft_material(s, 0.3);
    dempnm::test::add_random_packing(s, 100, Vec3(-radius, -radius, 0.0),
                                     Vec3(radius, radius, height), 0.8e-3, 1.2e-3, 2650.0, 12,
                                     radius);
    PlaneWall floor;
    floor.area = pi * radius * radius;
    s.planes.push_back(floor);
    PlaneWall lid = floor;
    lid.point = Vec3(0.0, 0.0, height);
    lid.normal = -Vec3::UnitZ();
    s.planes.push_back(lid);
    CylinderWall mould;
    mould.radius = radius;
    mould.height = height;
    const double r = 1e-3;
    const double target = s.wall_contact.normal_stiffness * 1e-2 * r / (4.0 * r * r);
    mould.control = WallControl::servo;
    mould.servo.target_stress = target;
    mould.servo.max_speed = 0.05;
    s.cylinders.push_back(mould);
    int inside = 0, k = 0;
    for (; k < 15000 && inside < 200; ++k) {
        s.step();
        const bool near = std::abs(s.cylinders[0].stress() - target) < 0.02 * target;
        inside = near && unbalanced_force_ratio(s) < 3e-3 ? inside + 1 : 0;
    }
    const CylinderWall& c = s.cylinders[0];
    EXPECT_EQ(inside, 200) << "after " << k << " steps the radial stress is " << c.stress()
                           << ", target " << target;
    EXPECT_LT(c.radius, radius); // it closed in
    EXPECT_GT(c.contact_count, 5);
    EXPECT_DOUBLE_EQ(c.stress(), c.radial_force / (2.0 * pi * c.radius * height));
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
        const Vec3& x = s.particles.position[p];
        EXPECT_LT(std::hypot(x.x(), x.y()), c.radius); // centres stay inside
    }
}

TEST(Walls, ServoCylinderFeedForwardAddsToTheServoSpeed) {
    // One sphere on the axis, far from the mould: no contact force, so the servo closes in at its
    // speed cap; the feed-forward velocity (outward positive) adds to it.
    auto make = [](double feed) {
        System s;
        dempnm::test::use_soft_material(s);
        s.particles.add(Vec3(0.0, 0.0, 5e-3), 1e-3, 2650.0, 0);
        s.integrator.fixed_timestep = 1e-6;
        CylinderWall mould;
        mould.radius = 1e-2;
        mould.height = 1e-2;
        mould.control = WallControl::servo;
        mould.servo.target_stress = 1e3;
        mould.servo.max_speed = 1e-3;
        mould.servo_feed_velocity = feed;
        s.cylinders.push_back(mould);
        s.run(100);
        return s.cylinders[0].radius;
    };
    EXPECT_NEAR(make(0.0), 1e-2 - 100 * 1e-6 * 1e-3, 1e-15);
    EXPECT_NEAR(make(4e-3), 1e-2 + 100 * 1e-6 * (4e-3 - 1e-3), 1e-15);
}

} // namespace
