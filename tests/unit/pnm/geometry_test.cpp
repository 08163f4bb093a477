// Pore-scale geometry against closed forms and the test vectors of model-brief §1.2–1.5 and §9.
// The brief prints its vectors with 5–6 significant digits; those are checked to half a unit of
// the last printed digit, and the closed forms behind them to 1e-12 relative.
#include "dempnm/pnm/geometry.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace dempnm::pnm {
namespace {

// |a − b| ≤ tol·|b|
::testing::AssertionResult near_rel(double a, double b, double tol) {
    if (std::abs(a - b) <= tol * std::abs(b))
        return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << a << " vs " << b << " (rel. diff "
                                         << std::abs(a - b) / std::abs(b) << " > " << tol << ")";
}

// Regular tetrahedron of edge 2 (four mutually touching unit spheres), positively oriented.
std::array<Vec3, 4> regular_tetrahedron() {
    const double k = 1.0 / std::sqrt(2.0);
    return {Vec3(k, k, k), Vec3(k, -k, -k), Vec3(-k, k, -k), Vec3(-k, -k, k)};
}

std::array<RegionVertex, 4> sphere_cell(const std::array<Vec3, 4>& p, double r) {
    std::array<RegionVertex, 4> c{};
    for (int i = 0; i < 4; ++i) {
        c[i].centre = p[i];
        c[i].radius = r;
    }
    return c;
}

RegionVertex wall_vertex(const Vec3& n, double offset) {
    RegionVertex v;
    v.is_wall = true;
    v.wall.normal = n;
    v.wall.offset = offset;
    return v;
}

TEST(PnmGeometry, RegularTetrahedronOfTouchingSpheres) {
    auto p = regular_tetrahedron();
    double v = tetrahedron_volume(p[0], p[1], p[2], p[3]);
    if (v < 0)
        std::swap(p[2], p[3]);
    v = tetrahedron_volume(p[0], p[1], p[2], p[3]);
    // V = a³/(6√2), a = 2
    EXPECT_TRUE(near_rel(v, 8.0 / (6.0 * std::sqrt(2.0)), 1e-14));
    EXPECT_TRUE(near_rel(v, 0.942809, 0.5e-6 / 0.942809));
    const double omega_exact = std::acos(23.0 / 27.0);
    EXPECT_TRUE(near_rel(omega_exact, 0.551286, 0.5e-6 / 0.551286));
    const auto cell = sphere_cell(p, 1.0);
    for (int i = 0; i < 4; ++i)
        EXPECT_TRUE(near_rel(region_solid_angle(cell, i), omega_exact, 1e-12));
    const double v_solid = 4.0 * spherical_sector_volume(omega_exact, 1.0);
    EXPECT_TRUE(near_rel(v_solid, 0.735047, 0.5e-6 / 0.735047));
    const double v_pore = tetrahedron_pore_volume(p, {1, 1, 1, 1});
    EXPECT_TRUE(near_rel(v_pore, v - v_solid, 1e-12));
    EXPECT_TRUE(near_rel(v_pore, 0.207762, 0.5e-6 / 0.207762));
    EXPECT_TRUE(near_rel(v_pore / v, 0.22036, 0.5e-5 / 0.22036));
    EXPECT_TRUE(near_rel(region_volume(cell), v, 1e-14));
    // R_b = √6/2 − 1: circumradius √6/2 of the edge-2 tetrahedron minus the sphere radius.
    EXPECT_TRUE(near_rel(pore_body_radius(cell), std::sqrt(6.0) / 2.0 - 1.0, 1e-12));
    EXPECT_TRUE(near_rel(pore_body_radius(cell), 0.224745, 0.5e-6 / 0.224745));
    // Orthocentre of equal spheres = circumcentre (origin), power R_c² − r² = 3/2 − 1.
    Vec3 o;
    double rho2 = 0;
    ASSERT_TRUE(orthocentre(cell, o, rho2));
    EXPECT_LT(o.norm(), 1e-14);
    EXPECT_TRUE(near_rel(rho2, 0.5, 1e-14));
}

TEST(PnmGeometry, PoreVolumeDoesNotDependOnVertexOrder) {
    auto p = regular_tetrahedron();
    const double a = tetrahedron_pore_volume(p, {1.0, 0.9, 0.8, 0.7});
    std::swap(p[0], p[1]);
    const double b = tetrahedron_pore_volume(p, {0.9, 1.0, 0.8, 0.7});
    EXPECT_TRUE(near_rel(a, b, 1e-13));
}

TEST(PnmGeometry, SolidAngleOfAnOctantAndTheSliverBranch) {
    EXPECT_TRUE(near_rel(solid_angle(Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()), pi / 2, 1e-15));
    // model-brief §1.2: apex (0.3, 0.3, 0.01) over the face (0,0,0), (1,0,0), (0,1,0): Ω > π.
    const Vec3 o(0.3, 0.3, 0.01);
    const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    const double omega = std::abs(solid_angle(a - o, b - o, c - o));
    EXPECT_NEAR(omega, 6.109, 0.5e-3);
    // Closed check of the branch: from a point inside a tetrahedron the four faces subtend 4π.
    const Vec3 d(0, 0, 1);
    const double sum =
        std::abs(solid_angle(a - o, b - o, c - o)) + std::abs(solid_angle(a - o, b - o, d - o)) +
        std::abs(solid_angle(a - o, c - o, d - o)) + std::abs(solid_angle(b - o, c - o, d - o));
    EXPECT_TRUE(near_rel(sum, 4 * pi, 1e-13));
}

TEST(PnmGeometry, TouchingTripleThroat) {
    const double h = std::sqrt(3.0);
    const auto s = throat_section(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, h, 0), 1, 1, 1);
    // A_void = √3 − π/2
    EXPECT_TRUE(near_rel(throat_void_area(s), std::sqrt(3.0) - pi / 2, 1e-13));
    EXPECT_TRUE(near_rel(throat_void_area(s), 0.161254, 0.5e-6 / 0.161254));
    EXPECT_TRUE(near_rel(equivalent_radius(throat_void_area(s)),
                         std::sqrt((std::sqrt(3.0) - pi / 2) / pi), 1e-13));
    EXPECT_TRUE(near_rel(equivalent_radius(throat_void_area(s)), 0.226559, 0.5e-6 / 0.226559));
    const double r_ins = inscribed_radius(s);
    EXPECT_TRUE(near_rel(r_ins, 2.0 / std::sqrt(3.0) - 1.0, 1e-13));
    EXPECT_TRUE(near_rel(r_ins, 0.154701, 0.5e-6 / 0.154701));
    const double r = msp_radius(s, r_ins);
    EXPECT_NEAR(r, 0.08834, 0.5e-5);
    // The root satisfies the MS-P balance: P_c A_NW = γ (L_NW + L_NS), i.e. ΔF(r) = 0.
    EXPECT_LT(std::abs(msp_force_balance(s, r)), 1e-12);
    EXPECT_LT(msp_force_balance(s, 0.9 * r), 0.0);
    EXPECT_GT(msp_force_balance(s, 1.1 * r), 0.0);
    EXPECT_NEAR(entry_pressure_msp(1.0, r), 11.32, 0.5e-2);
}

// model-brief §1.4 table (R = 1): r_ins, r_MSP, P_e R/γ for equal spheres with surface gaps.
struct MspRow {
    double gap, r_ins, r_msp, pe;
};

class MspTable : public ::testing::TestWithParam<MspRow> {};

TEST_P(MspTable, EqualSpheresWithGap) {
    const MspRow row = GetParam();
    const double d = 2.0 + row.gap;
    const auto s = throat_section(Vec3(0, 0, 0), Vec3(d, 0, 0),
                                  Vec3(d / 2, d * std::sqrt(3.0) / 2, 0), 1, 1, 1);
    const double r_ins = inscribed_radius(s);
    // Equilateral triangle: r_ins = d/√3 − 1 (circumradius minus the sphere radius).
    EXPECT_TRUE(near_rel(r_ins, d / std::sqrt(3.0) - 1.0, 1e-13));
    EXPECT_NEAR(r_ins, row.r_ins, 0.5e-5);
    const double r = msp_radius(s, r_ins);
    EXPECT_NEAR(r, row.r_msp, 0.5e-5);
    EXPECT_NEAR(entry_pressure_msp(1.0, r), row.pe, 0.5e-2);
    EXPECT_LT(std::abs(msp_force_balance(s, r)), 1e-12);
    EXPECT_LT(r, r_ins);
}

INSTANTIATE_TEST_SUITE_P(ModelBrief, MspTable,
                         ::testing::Values(MspRow{0.0, 0.15470, 0.08834, 11.32},
                                           MspRow{0.05, 0.18357, 0.10513, 9.51},
                                           MspRow{0.10, 0.21244, 0.12201, 8.20},
                                           MspRow{0.20, 0.27017, 0.15609, 6.41},
                                           MspRow{0.40, 0.38564, 0.22569, 4.43}));

TEST(PnmGeometry, MixedRadiusThroat) {
    const auto s = throat_section(Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(1, 1.9, 0), 1, 2, 0.8);
    const double r_ins = inscribed_radius(s);
    EXPECT_NEAR(r_ins, 0.25124, 0.5e-5);
    const double r = msp_radius(s, r_ins);
    EXPECT_NEAR(r, 0.17355, 0.5e-5);
    EXPECT_NEAR(1.0 / r, 5.76, 0.5e-2);
    // The section does not depend on where the facet sits in space.
    const Mat3 rot = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const Vec3 shift(5, -2, 7);
    const auto s2 = throat_section(rot * Vec3(0, 0, 0) + shift, rot * Vec3(3, 0, 0) + shift,
                                   rot * Vec3(1, 1.9, 0) + shift, 1, 2, 0.8);
    EXPECT_TRUE(near_rel(inscribed_radius(s2), r_ins, 1e-12));
    EXPECT_TRUE(near_rel(msp_radius(s2, inscribed_radius(s2)), r, 1e-10));
    EXPECT_TRUE(near_rel(throat_void_area(s2), throat_void_area(s), 1e-12));
}

TEST(PnmGeometry, WallThroatInscribedCircles) {
    WallPlane floor;
    floor.normal = Vec3::UnitZ();
    floor.offset = 0.0;
    // Two touching unit spheres resting on the wall: centre (1, ρ), √(1 + (1−ρ)²) = 1 + ρ → ρ =
    // 1/4.
    const auto s = throat_section(Vec3(0, 0, 1), Vec3(2, 0, 1), 1, 1, floor);
    EXPECT_TRUE(near_rel(inscribed_radius(s), 0.25, 1e-13));
    // Trapezoid area 2 × 1, minus two quarter discs.
    EXPECT_TRUE(near_rel(throat_void_area(s), 2.0 - pi / 2, 1e-13));
    // A unit sphere touching two perpendicular walls: the corner circle has ρ = 3 − 2√2.
    WallPlane side;
    side.normal = Vec3::UnitX();
    side.offset = 0.0;
    const auto c = throat_section(Vec3(1, 0, 1), 1, side, floor);
    EXPECT_TRUE(near_rel(inscribed_radius(c), 3.0 - 2.0 * std::sqrt(2.0), 1e-13));
    EXPECT_TRUE(near_rel(throat_void_area(c), 1.0 - pi / 4, 1e-13));
}

// A wall is the limit of a huge sphere touching its plane: the MS-P balance ΔF(r) of a wall section
// must be the limit of that of the triangle section with spheres of radius R → ∞ in place of the
// walls. The difference falls like 1/R (checked at R = 100 and 1000 for several r; beyond, the law
// of cosines with sides ~R loses the digits). The wall sections' roots are roots of their ΔF.
TEST(PnmGeometry, WallMspIsTheLimitOfAHugeSphere) {
    WallPlane floor;
    floor.normal = Vec3::UnitZ();
    WallPlane side;
    side.normal = Vec3::UnitX();
    const auto check = [](const ThroatSection& wall, auto make_triangle) {
        const double r_ins = inscribed_radius(wall);
        const double r = msp_radius(wall, r_ins);
        EXPECT_LT(r, r_ins);
        EXPECT_LT(std::abs(msp_force_balance(wall, r)), 1e-12);
        for (double f : {0.3, 0.5, 0.7, 0.9}) {
            std::array<double, 2> diff{};
            const double df_wall = msp_force_balance(wall, f * r_ins);
            for (int k = 0; k < 2; ++k) {
                const auto t = make_triangle(k == 0 ? 100.0 : 1000.0);
                diff[k] = std::abs(msp_force_balance(t, f * r_ins) - df_wall);
            }
            EXPECT_LT(diff[1], 1e-2 * (1.0 + std::abs(df_wall))) << f;
            EXPECT_LT(diff[1], 0.2 * diff[0]) << f; // ~1/R: the limit is the wall formula
        }
    };
    for (double gap : {0.0, 0.1, 0.3}) {
        const Vec3 a(0, 0, 1.0 + 0.5 * gap), b(2.0 + gap, 0, 1.2);
        check(throat_section(a, b, 1.0, 1.0, floor), [&](double big) {
            return throat_section(a, b, Vec3(0.5 * (a.x() + b.x()), 0, -big), 1.0, 1.0, big);
        });
    }
    for (const Vec3& a : {Vec3(1, 0, 1), Vec3(1.3, 0, 1.1)}) {
        check(throat_section(a, 1.0, side, floor), [&](double big) {
            return throat_section(a, Vec3(a.x(), 0, -big), Vec3(-big, 0, a.z()), 1.0, big, big);
        });
    }
}

TEST(PnmGeometry, RegionVolumesWithWalls) {
    // One sphere and three walls: the box between the centre and the corner.
    std::array<RegionVertex, 4> corner{};
    corner[0].centre = Vec3(0.5, 0.7, 0.9);
    corner[0].radius = 0.3;
    corner[1] = wall_vertex(Vec3::UnitX(), 0.0);
    corner[2] = wall_vertex(Vec3::UnitY(), 0.0);
    corner[3] = wall_vertex(Vec3::UnitZ(), 0.0);
    const double sign = region_volume(corner) > 0 ? 1.0 : -1.0;
    EXPECT_TRUE(near_rel(sign * region_volume(corner), 0.5 * 0.7 * 0.9, 1e-14));
    EXPECT_TRUE(near_rel(sign * region_solid_angle(corner, 0), pi / 2, 1e-14));
    // Ball tangent to three planes and the sphere: √3 (h − ρ) = r + ρ for a centre at (h, h, h).
    corner[0].centre = Vec3(2, 2, 2);
    EXPECT_TRUE(near_rel(pore_body_radius(corner),
                         (std::sqrt(3.0) * 2 - 0.3) / (std::sqrt(3.0) + 1), 1e-12));
    // Three spheres and a floor: truncated prism, projected area × mean height.
    std::array<RegionVertex, 4> prism{};
    prism[0].centre = Vec3(0, 0, 1);
    prism[1].centre = Vec3(2, 0, 2);
    prism[2].centre = Vec3(0, 3, 3);
    for (int i = 0; i < 3; ++i)
        prism[i].radius = 0.1;
    prism[3] = wall_vertex(Vec3::UnitZ(), 0.0);
    EXPECT_TRUE(near_rel(std::abs(region_volume(prism)), 3.0 * (1 + 2 + 3) / 3.0, 1e-14));
    // Two spheres and an edge: ∫ d1 d2 du with linear distances.
    std::array<RegionVertex, 4> edge{};
    edge[0].centre = Vec3(1, 2, 0);
    edge[1].centre = Vec3(3, 4, 5);
    edge[0].radius = edge[1].radius = 0.1;
    edge[2] = wall_vertex(Vec3::UnitX(), 0.0);
    edge[3] = wall_vertex(Vec3::UnitY(), 0.0);
    EXPECT_TRUE(near_rel(std::abs(region_volume(edge)),
                         5.0 * (2 * 1 * 2 + 2 * 3 * 4 + 1 * 4 + 2 * 3) / 6.0, 1e-14));
}

TEST(PnmGeometry, RootsAndEntryPressures) {
    EXPECT_DOUBLE_EQ(smallest_positive_root(1, -3, 2), 1.0);
    EXPECT_DOUBLE_EQ(smallest_positive_root(0, 2, -4), 2.0);
    EXPECT_TRUE(std::isnan(smallest_positive_root(1, 0, 1)));
    EXPECT_TRUE(std::isnan(smallest_positive_root(1, 3, 2)));
    EXPECT_DOUBLE_EQ(entry_pressure_msp(0.0728, 3.64e-6), 0.0728 / 3.64e-6);
    EXPECT_DOUBLE_EQ(entry_pressure_inscribed(0.0728, 0.0, 1e-6), 2 * 0.0728 / 1e-6);
    EXPECT_NEAR(entry_pressure_inscribed(0.0728, pi / 3, 1e-6), 0.0728 / 1e-6, 1e-6);
    EXPECT_TRUE(std::isinf(entry_pressure_msp(0.0728, 0.0)));
}

} // namespace
} // namespace dempnm::pnm
