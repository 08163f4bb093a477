// The capillary-stress estimate without DEM (issue 11's sensitivity) on a small prepared
// specimen, against closed forms and invariants:
// * saturated (every β = 1), σ_cap is the sum over the touching pairs of s π r_min² l⊗l/|l|
//   over the mould's volume, computed here from the positions alone; so χ = σ_cap,r/s does not
//   depend on s while the network holds all its water;
// * S_r does not rise with suction, and without trapping it ends no higher than with it;
// * the estimate leaves the specimen as it was (it works on a copy).
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/lab/capillary_estimate.hpp"
#include "dempnm/lab/specimen.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace dempnm::lab {
namespace {

const dem::System& specimen() {
    static const dem::System s = [] {
        ParamSet p(join_schemas({specimen_schema(), dem::dem_schema()}));
        p.set_integer("specimen.particles", 300, "test");
        p.set_number("specimen.d_min", 11.7e-6, "test");
        p.set_number("specimen.d_max", 34.5e-6, "test");
        p.set_number("compression.target_void_ratio", 0.0, "test");
        dem::System sys;
        dem::apply_dem_parameters(p, sys);
        sys.contact.friction = 0.5;
        (void)prepare_specimen(specimen_params(p), sys, 2710.0, {});
        return sys;
    }();
    return s;
}

} // namespace

TEST(CapillaryEstimate, SaturatedStressIsTheSumOverTouchingPairs) {
    const dem::System& s = specimen();
    const double suction = 2e3; // far below any entry pressure of 10-35 um spheres
    const auto pts = estimate_capillary_stress(s, {}, {suction, 2 * suction});
    ASSERT_EQ(pts.size(), 2u);
    ASSERT_EQ(pts[0].degree_of_saturation, 1.0);
    ASSERT_EQ(pts[0].mean_beta, 1.0);
    Mat3 sum = Mat3::Zero();
    const auto& x = s.particles.position;
    const auto& r = s.particles.radius;
    for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t j = i + 1; j < x.size(); ++j) {
            const Vec3 l = x[j] - x[i];
            const double d = l.norm();
            if (d >= r[i] + r[j])
                continue;
            const double rm = std::min(r[i], r[j]);
            sum += suction * M_PI * rm * rm * (l * l.transpose()) / d;
        }
    SpecimenGeometry geo;
    const double v = geo.measure(s).volume;
    const double radial = 0.5 * (sum(0, 0) + sum(1, 1)) / v;
    EXPECT_GT(radial, 0.0);
    EXPECT_NEAR(pts[0].radial_stress, radial, 1e-3 * radial);
    EXPECT_NEAR(pts[0].mean_stress, sum.trace() / 3.0 / v, 1e-3 * radial);
    EXPECT_NEAR(pts[1].chi, pts[0].chi, 1e-3 * pts[0].chi) << "chi does not depend on s at S_r = 1";
}

TEST(CapillaryEstimate, SaturationFallsWithSuctionAndTrappingKeepsWater) {
    const dem::System& s = specimen();
    const dem::System before = s;
    const std::vector<double> grid{0, 10e3, 20e3, 30e3, 40e3, 60e3, 100e3, 200e3};
    coupling::CouplingOptions on, off;
    off.trapping = false;
    const auto a = estimate_capillary_stress(s, on, grid);
    const auto b = estimate_capillary_stress(s, off, grid);
    for (std::size_t k = 1; k < grid.size(); ++k) {
        EXPECT_LE(a[k].degree_of_saturation, a[k - 1].degree_of_saturation + 1e-12) << grid[k];
        EXPECT_LE(b[k].degree_of_saturation, b[k - 1].degree_of_saturation + 1e-12) << grid[k];
        EXPECT_LE(b[k].degree_of_saturation, a[k].degree_of_saturation + 1e-12) << grid[k];
        EXPECT_GE(a[k].radial_stress, 0.0);
    }
    EXPECT_LT(a.back().degree_of_saturation, 1.0) << "air has entered by 200 kPa";
    EXPECT_EQ(a[0].radial_stress, 0.0) << "no force at s = 0";
    EXPECT_EQ(s.particles.position, before.particles.position) << "the specimen is not changed";
}

} // namespace dempnm::lab
