// The flexible membrane (lab/boundary/membrane): forces, area and enclosed volume against closed
// forms on arrangements whose answer is known, closedness, state round trip, and the Love–Weber
// radial stress at isotropic equilibrium of a lattice held by the membrane.
#include "dempnm/core/error.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/lab/boundary/membrane.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace dempnm {
namespace {

dem::PlaneWall platen(const std::string& name, double z, double nz) {
    dem::PlaneWall w;
    w.name = name;
    w.point = Vec3(0, 0, z);
    w.normal = Vec3(0, 0, nz);
    return w;
}

/// Concentric rings of spheres (radius r) at spacing s in aligned layers, the outer ring of
/// n_outer spheres at radius R; platens tangent to the first and last layers.
struct Rings {
    dem::System s;
    double R = 0, H = 0, r = 0;
    std::size_t outer = 0;
};

Rings make_rings(int n_outer, int layers, double s_space, double r) {
    Rings g;
    g.r = r;
    g.R = n_outer * s_space / (2.0 * pi);
    g.H = (layers - 1) * s_space + 2.0 * r;
    std::int64_t id = 0;
    const int rings = static_cast<int>(std::ceil(g.R / s_space));
    for (int l = 0; l < layers; ++l) {
        const double z = r + l * s_space;
        g.s.particles.add(Vec3(0, 0, z), r, 2700.0, id++);
        for (int k = rings; k >= 1; --k) {
            const double rk = k == rings ? g.R : g.R * k / rings;
            const int n =
                k == rings ? n_outer : static_cast<int>(std::round(2 * pi * rk / s_space));
            for (int j = 0; j < n; ++j) {
                const double a = 2 * pi * (j + 0.25 * (k % 2)) / n;
                g.s.particles.add(Vec3(rk * std::cos(a), rk * std::sin(a), z), r, 2700.0, id++);
            }
        }
    }
    g.s.planes.push_back(platen("bottom", 0.0, 1.0));
    g.s.planes.push_back(platen("top", g.H, -1.0));
    return g;
}

/// A simple cubic lattice of n × n × layers touching spheres of radius r, platens tangent.
dem::System make_lattice(int n, int layers, double r) {
    dem::System s;
    std::int64_t id = 0;
    const double a = 2.0 * r;
    const double off = 0.5 * (n - 1) * a;
    for (int l = 0; l < layers; ++l)
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                s.particles.add(Vec3(i * a - off, j * a - off, r + l * a), r, 2700.0, id++);
    s.planes.push_back(platen("bottom", 0.0, 1.0));
    s.planes.push_back(platen("top", layers * a, -1.0));
    return s;
}

std::vector<Vec3> membrane_forces(dem::System& s, lab::Membrane& m) {
    std::vector<Vec3> f(s.particles.size(), Vec3::Zero()), t(s.particles.size(), Vec3::Zero());
    m.compute(s.particles);
    m.add_particle_forces(f, t, 0, s.particles.size());
    return f;
}

TEST(Membrane, ForcesOnACylinderOfRingsSumToPressureTimesOffsetArea) {
    Rings g = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams p;
    p.pressure = 10e3;
    p.lateral_alpha = 3.0; // a sparse arrangement: keep the peeling off the outer rings
    lab::Membrane m(p);
    m.attach(g.s, 0, 1);
    EXPECT_EQ(m.open_edges(), 0u);
    const auto f = membrane_forces(g.s, m);
    double radial = 0.0;
    Vec3 sum = Vec3::Zero();
    std::size_t loaded = 0;
    for (std::size_t k = 0; k < f.size(); ++k) {
        const Vec3& x = g.s.particles.position[k];
        const Vec3 rhat = Vec3(x.x(), x.y(), 0).normalized();
        if (f[k].squaredNorm() > 0) {
            ++loaded;
            radial -= f[k].dot(rhat);
        }
        sum += f[k];
    }
    EXPECT_EQ(loaded, 24u * 8u); // the outer rings only
    // The offset surface of the 24-gon prism: area (P + 2π r) H with the perimeter
    // P = 48 R sin(π/24); each vertex force is the sum of two faces' forces, whose normals are
    // ±π/24 off the radial direction, so the radial sum is σ3 A_d cos(π/24), and it is within
    // 1.2 % of σ3 times the area of the round cylinder of radius R + r.
    const double n = 24;
    const double a_d = (2 * n * g.R * std::sin(pi / n) + 2 * pi * g.r) * g.H;
    EXPECT_NEAR(radial / (p.pressure * a_d * std::cos(pi / n)), 1.0, 1e-3);
    const double exact = p.pressure * 2 * pi * (g.R + g.r) * g.H;
    EXPECT_NEAR(radial / exact, 1.0, 0.012);
    EXPECT_LT(sum.norm(), 1e-9 * exact); // a closed tube: the forces balance
    const auto geo = m.geometry();
    EXPECT_NEAR(geo.area / a_d, 1.0, 1e-9);
    EXPECT_NEAR(geo.area / (2 * pi * (g.R + g.r) * g.H), 1.0, 0.01);
    EXPECT_NEAR(geo.mean_curvature / (pi * g.H), 1.0, 1e-6); // Σ ½ L θ of a prism = π H
    EXPECT_NEAR(geo.volume / (pi * std::pow(g.R + g.r, 2) * g.H), 1.0, 0.015);
}

TEST(Membrane, PlatenAreasAreTheRimsAndBalanceTheAxialResultant) {
    // A prism of 24-sided rings: each platen's rim is the 24-gon of radius R, area
    // ½ n R² sin(2π/n), grown by the offset r to A + P r + π r².
    Rings g = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams p;
    p.lateral_alpha = 3.0;
    lab::Membrane m(p);
    m.attach(g.s, 0, 1);
    const double n = 24;
    const double polygon = 0.5 * n * g.R * g.R * std::sin(2 * pi / n);
    const double perimeter = 2 * n * g.R * std::sin(pi / n);
    for (int w : {0, 1})
        EXPECT_NEAR(m.platen_area(w) / (polygon + perimeter * g.r + pi * g.r * g.r), 1.0, 1e-9);
    // A measurement right after a (re)build sees the new facets' forces, not zeros.
    const Mat3 after_build = m.love_weber_moment();
    membrane_forces(g.s, m);
    EXPECT_GT(after_build.norm(), 0.0);
    EXPECT_EQ(after_build, m.love_weber_moment());
    // A frustum: each layer's rings widened by 3 % over the one below. Under a uniform pressure
    // the closed surface (lateral + two rims) carries no resultant, so the lateral forces' axial
    // sum is σ3 (A_top − A_bottom) without the offset: pushing up where the top is wider, so that
    // the bottom platen carries σ3 A_bottom, less than the top's σ3 A_top.
    Rings c = make_rings(24, 8, 20e-6, 9e-6);
    for (std::size_t k = 0; k < c.s.particles.size(); ++k) {
        Vec3& x = c.s.particles.position[k];
        const double widen = 1.0 + 0.03 * std::round((x.z() - c.r) / 20e-6);
        x.x() *= widen;
        x.y() *= widen;
    }
    p.radius_offset = false;
    p.pressure = 10e3;
    lab::Membrane cone(p);
    cone.attach(c.s, 0, 1);
    EXPECT_EQ(cone.open_edges(), 0u);
    const double bottom = cone.platen_area(0), top = cone.platen_area(1);
    EXPECT_NEAR(bottom / polygon, 1.0, 1e-9);
    EXPECT_NEAR(top / (polygon * std::pow(1.0 + 0.03 * 7, 2)), 1.0, 1e-9);
    double axial = 0.0;
    for (const Vec3& f : membrane_forces(c.s, cone))
        axial += f.z();
    EXPECT_NEAR(axial / (p.pressure * (top - bottom)), 1.0, 1e-9);
}

TEST(Membrane, VolumeOfACubicLatticeWithinOnePercent) {
    const double r = 10e-6;
    for (int n : {6, 8}) {
        dem::System s = make_lattice(n, 8, r);
        lab::Membrane m(lab::MembraneParams{});
        m.attach(s, 0, 1);
        EXPECT_EQ(m.open_edges(), 0u) << n;
        const double exact = std::pow(n * 2 * r, 2) * 8 * 2 * r; // the lattice's cells
        const auto geo = m.geometry();
        EXPECT_NEAR(geo.volume / exact, 1.0, 0.01) << n;
        // Through the centres: the square prism of side (n − 1) 2r.
        EXPECT_NEAR(geo.centre_volume / (std::pow((n - 1) * 2 * r, 2) * 16 * r), 1.0, 1e-9);
        EXPECT_NEAR(geo.centre_area / (4 * (n - 1) * 2 * r * 16 * r), 1.0, 1e-9);
    }
}

TEST(Membrane, StateRoundTripKeepsTheTopology) {
    dem::System s = make_lattice(5, 6, 10e-6);
    lab::Membrane a(lab::MembraneParams{});
    a.attach(s, 0, 1);
    const auto fa = membrane_forces(s, a);
    lab::Membrane b(lab::MembraneParams{});
    b.load_state(a.save_state());
    dem::System s2 = s;
    s2.clear_hooks();
    b.reattach(s2, 0, 1);
    const auto fb = membrane_forces(s2, b);
    ASSERT_EQ(fa.size(), fb.size());
    for (std::size_t k = 0; k < fa.size(); ++k)
        EXPECT_EQ(fa[k], fb[k]);
    EXPECT_EQ(a.facet_count(), b.facet_count());
    EXPECT_THROW(b.load_state(a.save_state().substr(0, 20)), InputError);
}

TEST(Membrane, StateKeepsTheLastForcesSoALoadedStateMeasuresAsTheSavedOne) {
    // Between two steps the measures read the last step's forces, computed before the particles
    // moved. A state loaded and reattached there (a shared consolidation, a resume) measures
    // the same, bit for bit, not the forces at the moved positions.
    dem::System s = make_lattice(5, 6, 10e-6);
    lab::Membrane a(lab::MembraneParams{});
    a.attach(s, 0, 1);
    for (Vec3& x : s.particles.position) { // the step's update after the forces
        x.x() *= 1.002;
        x.y() *= 0.999;
    }
    lab::Membrane b(lab::MembraneParams{});
    b.load_state(a.save_state());
    dem::System s2 = s;
    s2.clear_hooks();
    b.reattach(s2, 0, 1);
    EXPECT_EQ(b.lateral_stress(), a.lateral_stress());
    EXPECT_EQ(b.total_force(), a.total_force());
    EXPECT_TRUE(b.love_weber_moment() == a.love_weber_moment());
    // A fresh attach at the moved positions computes other forces: the check can fail.
    lab::Membrane c(lab::MembraneParams{});
    dem::System s3 = s;
    s3.clear_hooks();
    c.attach(s3, 0, 1);
    EXPECT_NE(c.lateral_stress(), a.lateral_stress());
}

TEST(Membrane, IsotropicEquilibriumGivesLoveWeberRadialStressEqualToThePressure) {
    // A frictionless cubic lattice of touching spheres held by the membrane and two servo
    // platens at the same stress: straight force chains, equilibrium in a few thousand steps.
    // The offset correction is exact for a round specimen; at the four sharp corners of an
    // n × n lattice it spreads the corners' share over the faces, and the radial stress comes
    // out low by ≈ (1 − π/4)/n² + π/(4 n²) ... : 1.6 % at n = 12 (4 % at n = 6).
    const double r = 10e-6, sigma = 10e3;
    dem::System s = make_lattice(12, 6, r);
    s.contact.friction = 0.0;
    s.wall_contact.friction = 0.0;
    s.neighbours.parallel_min_items = 1u << 30; // one thread: a shared CI machine
    lab::MembraneParams p;
    p.pressure = sigma;
    p.rebuild_interval = 0;
    p.rebuild_displacement = 0.0;
    lab::Membrane m(p);
    m.attach(s, 0, 1);
    for (int it = 0; it < 40; ++it) {
        const auto g = m.geometry();
        const double area = g.volume / (s.planes[1].point.z() - s.planes[0].point.z());
        for (auto& w : s.planes) {
            w.area = area;
            w.control = dem::WallControl::servo;
            w.servo.target_stress = sigma;
            w.servo.max_speed = 1e-3;
        }
        s.run(200);
    }
    const auto g = m.geometry();
    const Mat3 lw = dem::love_weber_stress(s, g.volume) + m.love_weber_moment() / g.volume;
    const double radial = -0.5 * (lw(0, 0) + lw(1, 1));
    const double axial = -lw(2, 2);
    EXPECT_NEAR(radial / sigma, 1.0, 0.02);
    EXPECT_NEAR(axial / sigma, 1.0, 0.02);
    EXPECT_LT(dem::unbalanced_force_ratio(s), 1e-2);
}

TEST(Membrane, LateralStressIsTheStressItsAppliedForcesExert) {
    // 24-gon prism of rings (R = 24 s / 2π, particle radius r = offset d, height H): with the
    // forces at the particle surfaces, −½ (M_xx + M_yy) = σ3 (A_d/A) (V_c + ½ r A_c cos(π/24)),
    // V_c = 12 R² sin(π/12) H, A_c = 48 R sin(π/24) H, V_d = V_c + A_c d + π H d²; the ratio
    // to σ3 is 0.99845 (the vertex forces are ±π/24 off the radial direction).
    Rings g = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams p;
    p.pressure = 10e3;
    p.lateral_alpha = 3.0;
    lab::Membrane m(p);
    m.attach(g.s, 0, 1);
    const double n = 24, d = g.r;
    const double vc = 0.5 * n * g.R * g.R * std::sin(2 * pi / n) * g.H;
    const double ac = 2 * n * g.R * std::sin(pi / n) * g.H;
    const double vd = vc + ac * d + pi * g.H * d * d;
    const double scale = (ac + 2 * pi * g.H * d) / ac;
    const double expected = p.pressure * scale * (vc + 0.5 * g.r * ac * std::cos(pi / n)) / vd;
    // (to 1e-5: the offset factor uses the measured M, πH within a few 1e-6 on this surface)
    EXPECT_NEAR(m.lateral_stress() / expected, 1.0, 1e-5); // valid right after attach
    EXPECT_NEAR(m.lateral_stress() / p.pressure, 1.0, 2e-3);
    // The measure is what the forces as applied exert, not the set value: a pressure step shows
    // only once the forces have been applied (one step), and then in full.
    const double before = m.lateral_stress();
    m.set_pressure(3 * p.pressure);
    EXPECT_EQ(m.lateral_stress(), before);
    g.s.run(1);
    EXPECT_NEAR(m.lateral_stress() / (3 * before), 1.0, 1e-6);
    // Forces that are not applied (no hook: the measure of a System that has not stepped with
    // this membrane's forces) — a fresh membrane whose forces were zeroed by a puncture of every
    // vertex exerts nothing.
    lab::Membrane empty(p);
    Rings h = make_rings(24, 8, 20e-6, 9e-6);
    empty.attach(h.s, 0, 1);
    for (std::size_t k = 0; k < empty.vertex_count(); ++k)
        empty.puncture(k);
    EXPECT_EQ(empty.facet_count(), 0u);
    EXPECT_EQ(empty.lateral_stress(), 0.0);
}

TEST(Membrane, WindingNumberIsOneInsideAndZeroOutside) {
    Rings g = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams p;
    p.lateral_alpha = 3.0;
    lab::Membrane m(p);
    m.attach(g.s, 0, 1);
    EXPECT_NEAR(m.winding_number(Vec3(0, 0, 0.5 * g.H)), 1.0, 1e-9);
    EXPECT_NEAR(m.winding_number(Vec3(0.5 * g.R, 0.2 * g.R, 0.05 * g.H)), 1.0, 1e-9);
    EXPECT_NEAR(m.winding_number(Vec3(2 * g.R, 0, 0.5 * g.H)), 0.0, 1e-9);
    EXPECT_NEAR(m.winding_number(Vec3(0, 0, 2 * g.H)), 0.0, 1e-9);
    EXPECT_TRUE(m.particles_outside().empty());
}

TEST(Membrane, TheEscapeCheckAgreesWithTheWindingNumberOfEveryParticle) {
    // particles_outside() asks for the winding number only where its bound per (angle, height)
    // bin cannot place a particle inside. Against the winding number of every particle's
    // innermost point: particles of the inner rings moved out to radii across the surface
    // (R − 2r to R + 3r, at angles on and between the outer columns, at heights from the
    // platens to mid-height), so that some end up just inside it, some just outside.
    Rings g = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams p;
    p.lateral_alpha = 3.0;
    lab::Membrane m(p);
    m.attach(g.s, 0, 1);
    ASSERT_EQ(m.open_edges(), 0u);
    std::vector<char> corner(g.s.particles.size(), 0);
    for (std::size_t k = 0; k < m.vertex_count(); ++k)
        corner[m.vertex_particle(k)] = 1;
    auto& x = g.s.particles.position;
    int moved = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
        const double rr = std::hypot(x[k].x(), x[k].y());
        if (corner[k] || rr < 0.3 * g.R)
            continue;
        const double a = 2 * pi * (moved % 37) / 37.0;
        const double out = g.R - 2 * g.r + 5 * g.r * (moved % 23) / 22.0;
        x[k] = Vec3(out * std::cos(a), out * std::sin(a), x[k].z());
        ++moved;
    }
    ASSERT_GT(moved, 40);
    std::vector<std::int64_t> expected;
    for (std::size_t k = 0; k < x.size(); ++k) {
        if (corner[k])
            continue;
        const double rr = std::hypot(x[k].x(), x[k].y());
        const Vec3 inner = rr > g.r ? Vec3(x[k] - g.r / rr * Vec3(x[k].x(), x[k].y(), 0.0))
                                    : Vec3(0.0, 0.0, x[k].z());
        if (m.winding_number(inner) < 0.5)
            expected.push_back(g.s.particles.id[k]);
    }
    std::sort(expected.begin(), expected.end());
    EXPECT_GT(expected.size(), 5u);
    EXPECT_LT(expected.size(), static_cast<std::size_t>(moved));
    EXPECT_EQ(m.particles_outside(), expected);
}

TEST(Membrane, AParticleOutsideTheSurfaceIsCountedAsEscapedAtTheNextRebuild) {
    // An inner-ring particle moved out to R + 2r, between two outer columns: it is outside the
    // surface, yet inside the fail-safe cylinder (R + r + 4 r), which alone would never count it.
    Rings g = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams p;
    p.lateral_alpha = 3.0;
    p.rebuild_interval = 1;
    lab::Membrane m(p);
    m.attach(g.s, 0, 1);
    m.after_chunk(); // not due yet (no step): nothing is outside
    EXPECT_EQ(m.escaped_particles(), 0u);
    std::size_t victim = g.s.particles.size();
    for (std::size_t k = 0; k < g.s.particles.size() && victim == g.s.particles.size(); ++k) {
        const Vec3& x = g.s.particles.position[k];
        const double rr = std::hypot(x.x(), x.y());
        if (rr > 0.5 * g.R && rr < 0.9 * g.R && x.z() > 0.4 * g.H && x.z() < 0.6 * g.H)
            victim = k;
    }
    ASSERT_LT(victim, g.s.particles.size());
    const double a = pi / 24; // half-way between the columns at angles 0 and 2π/24
    const double out = g.R + 2 * g.r;
    g.s.particles.position[victim] =
        Vec3(out * std::cos(a), out * std::sin(a), g.s.particles.position[victim].z());
    ASSERT_LT(out + g.r, g.s.cylinders[0].radius); // the fail-safe would not see it
    const auto outside = m.particles_outside();
    ASSERT_EQ(outside.size(), 1u);
    EXPECT_EQ(outside[0], g.s.particles.id[victim]);
    g.s.step_count += 1; // a rebuild is due
    EXPECT_TRUE(m.after_chunk());
    EXPECT_EQ(m.escaped_particles(), 1u);
    // The rebuild wrapped the surface around it again: an escape that was recaptured, not a
    // particle outside at the end (the summary reports both).
    EXPECT_TRUE(m.particles_outside().empty());
}

TEST(Membrane, APunctureLetsTheSpecimenOutAndIsCaught) {
    // A frictionless cubic lattice held at a membrane pressure of 1 MPa by fixed platens. With a
    // hole at the star of one face vertex, nothing holds the row behind it: the pressure on the
    // opposite face pushes the row out through the hole, and the escape detector must see the
    // particle that leaves. The surface is not rebuilt (it would wrap the particle again).
    const double r = 10e-6;
    dem::System s = make_lattice(6, 5, r);
    s.contact.friction = 0.0;
    s.wall_contact.friction = 0.0;
    s.neighbours.parallel_min_items = 1u << 30;
    lab::MembraneParams p;
    p.pressure = 1e6;
    p.rebuild_interval = 0;
    p.rebuild_displacement = 0.0;
    lab::Membrane m(p);
    m.attach(s, 0, 1);
    ASSERT_EQ(m.open_edges(), 0u);
    s.run(500);
    EXPECT_TRUE(m.particles_outside().empty());
    // The vertex at the middle of the +x face, mid-height.
    std::size_t hole = m.vertex_count();
    double best = 1e300;
    for (std::size_t k = 0; k < m.vertex_count(); ++k) {
        const Vec3& x = s.particles.position[m.vertex_particle(k)];
        const double dist = std::hypot(x.y() - r, x.z() - 5 * r) + std::abs(x.x() - 5 * r);
        if (dist < best) {
            best = dist;
            hole = k;
        }
    }
    ASSERT_LT(hole, m.vertex_count());
    const std::int64_t id = s.particles.id[m.vertex_particle(hole)];
    m.puncture(hole);
    EXPECT_GT(m.open_edges(), 0u);
    std::vector<std::int64_t> seen;
    for (int k = 0; k < 100 && seen.empty(); ++k) {
        s.run(1000);
        seen = m.particles_outside();
    }
    ASSERT_FALSE(seen.empty()) << "nothing left through the hole";
    EXPECT_NE(std::find(seen.begin(), seen.end(), id), seen.end());
    // It has left the face (x = 5 r at the start) by more than a radius: wholly outside, not the
    // borderline winding number of a point in the plane of the hole.
    std::size_t at = s.particles.size();
    for (std::size_t k = 0; k < s.particles.size(); ++k)
        if (s.particles.id[k] == id)
            at = k;
    ASSERT_LT(at, s.particles.size());
    EXPECT_GT(s.particles.position[at].x(), 6 * r);
    EXPECT_EQ(m.winding_number(s.particles.position[at]) < 0.5, true);
    // ... and still inside the fail-safe cylinder, which alone would not have counted it.
    const Vec3& x = s.particles.position[at];
    EXPECT_LT(std::hypot(x.x(), x.y()) + r, s.cylinders[0].radius);
    EXPECT_EQ(m.escaped_particles(), 0u); // (counted at a rebuild; this surface is never rebuilt)
}

TEST(Membrane, WaterPullAddsToThePressureOnTheParticlesAndSurvivesItsState) {
    // The pore-pressure model's boundary rule for the membrane: the water pulls it with T, which
    // it transmits, so the particles are pressed as by σ3 + T; its state keeps T.
    Rings g = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams p;
    p.pressure = 10e3;
    p.lateral_alpha = 3.0;
    lab::Membrane wet(p);
    wet.attach(g.s, 0, 1);
    wet.set_fluid_tension(7e3);
    const auto f = membrane_forces(g.s, wet);
    Rings h = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams q = p;
    q.pressure = 17e3;
    lab::Membrane dry(q);
    dry.attach(h.s, 0, 1);
    const auto e = membrane_forces(h.s, dry);
    ASSERT_EQ(f.size(), e.size());
    for (std::size_t k = 0; k < f.size(); ++k)
        EXPECT_LT((f[k] - e[k]).norm(), 1e-12 * std::max(1e-30, e[k].norm())) << k;
    EXPECT_EQ(wet.pressure(), 10e3) << "the net lateral stress stays sigma_3";
    // The net lateral stress is what the membrane exerts less the pull.
    EXPECT_NEAR(wet.net_lateral_stress(), wet.lateral_stress() - 7e3, 1e-9 * 7e3);
    // The gain scales the pull alone (the stress control sets it to 1 / exerted share): with
    // gain g the particles are pressed as by σ3 + g T.
    wet.set_fluid_gain(1.5);
    const auto fg = membrane_forces(g.s, wet);
    Rings k = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams r = p;
    r.pressure = 10e3 + 1.5 * 7e3;
    lab::Membrane gained(r);
    gained.attach(k.s, 0, 1);
    const auto eg = membrane_forces(k.s, gained);
    for (std::size_t i = 0; i < fg.size(); ++i)
        EXPECT_LT((fg[i] - eg[i]).norm(), 1e-12 * std::max(1e-30, eg[i].norm())) << i;
    lab::Membrane back(p);
    back.load_state(wet.save_state());
    EXPECT_EQ(back.fluid_tension(), 7e3);
    EXPECT_EQ(back.fluid_gain(), 1.5);
    back.load_state(dry.save_state());
    EXPECT_EQ(back.fluid_tension(), 0.0);
    EXPECT_EQ(back.fluid_gain(), 1.0);
}

TEST(Membrane, UnevenWaterPullIsBalancedAcrossTheAxisAndSurvivesItsState) {
    // The water pulls the particles with a resultant across the axis where the mantle is wetted
    // on one side (pore pressure at partial saturation). balance_fluid_resultant gives the pull
    // a first harmonic g · (x − a) whose forces cancel it exactly: the specimen has no net
    // sideways force and cannot drift; the state keeps g.
    Rings g = make_rings(24, 8, 20e-6, 9e-6);
    lab::MembraneParams p;
    p.pressure = 10e3;
    p.lateral_alpha = 3.0;
    lab::Membrane m(p);
    m.attach(g.s, 0, 1);
    const auto uniform = membrane_forces(g.s, m);
    g.s.particles.fluid_force.assign(g.s.particles.size(), Vec3::Zero());
    const Vec3 pull(3e-6, -1e-6, 2e-6); // on one particle: the z part is the platens' business
    g.s.particles.fluid_force[5] = pull;
    m.balance_fluid_resultant();
    const auto balanced = membrane_forces(g.s, m);
    Vec3 change = Vec3::Zero();
    for (std::size_t k = 0; k < balanced.size(); ++k)
        change += balanced[k] - uniform[k];
    EXPECT_NEAR(change.x(), -pull.x(), 1e-9 * pull.norm());
    EXPECT_NEAR(change.y(), -pull.y(), 1e-9 * pull.norm());
    // A pressure varying linearly across a vertical mantle has no axial resultant.
    EXPECT_NEAR(change.z(), 0.0, 1e-9 * pull.norm());
    // g = F / (V A_d / A) (divergence theorem over the surface through the centres, V its
    // volume, and the offset factor A_d / A of the forces): within 1 %.
    const auto shape = m.geometry();
    const double v = shape.centre_volume * shape.area / shape.centre_area;
    EXPECT_NEAR(std::hypot(m.fluid_gradient()[0], m.fluid_gradient()[1]),
                std::hypot(pull.x(), pull.y()) / v, 0.01 * std::hypot(pull.x(), pull.y()) / v);
    lab::Membrane back(p);
    back.load_state(m.save_state());
    EXPECT_EQ(back.fluid_gradient(), m.fluid_gradient());
    // No fluid forces: no gradient.
    g.s.particles.fluid_force.clear();
    m.balance_fluid_resultant();
    EXPECT_EQ(m.fluid_gradient()[0], 0.0);
    EXPECT_EQ(m.fluid_gradient()[1], 0.0);
}

} // namespace
} // namespace dempnm
