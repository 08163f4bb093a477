// The q noise of a triaxial curve (lab::deviator_stress_noise), which decides whether the study's
// report can tell two peak strengths apart: zero on a noiseless line whatever its slope, the
// known standard deviation of noise added to a trend, only the last window of the curve.
#include "dempnm/core/rng.hpp"
#include "dempnm/lab/study.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace dempnm::lab;

namespace {

/// q = q0 + slope ε_a (+ uniform noise of standard deviation sigma) at strain steps of 0.002.
std::vector<CurvePoint> curve(int n, double q0, double slope, double sigma, std::uint64_t seed) {
    dempnm::Rng rng(seed);
    std::vector<CurvePoint> c;
    const double half_width = sigma * std::sqrt(3.0); // uniform on [−w, w] has σ = w / √3
    for (int k = 0; k < n; ++k) {
        CurvePoint p;
        p.axial_strain = 0.002 * k;
        p.deviator_stress = q0 + slope * p.axial_strain + rng.uniform(-half_width, half_width);
        c.push_back(p);
    }
    return c;
}

} // namespace

TEST(StudyNoise, ZeroOnANoiselessTrend) {
    EXPECT_NEAR(deviator_stress_noise(curve(50, 40e3, -2e5, 0.0, 1), 0.05), 0.0, 1e-9);
}

TEST(StudyNoise, RecoversTheStandardDeviationOfTheNoise) {
    // 2,000 points in the window: the estimate's relative error is about 1/√(2n) ≈ 1.6 %.
    const double sigma = 3e3;
    const auto c = curve(4000, 40e3, 1e5, sigma, 7);
    EXPECT_NEAR(deviator_stress_noise(c, 0.002 * 2000) / sigma, 1.0, 0.06);
}

TEST(StudyNoise, UsesOnlyTheLastWindow) {
    // A noisy first half and a clean second half: the estimate over the second half is zero.
    auto c = curve(100, 40e3, 0.0, 5e3, 3);
    for (std::size_t k = 50; k < c.size(); ++k)
        c[k].deviator_stress = 40e3 - 1e4 * c[k].axial_strain;
    EXPECT_NEAR(deviator_stress_noise(c, 0.002 * 40), 0.0, 1e-9);
    EXPECT_GT(deviator_stress_noise(c, 1.0), 1e3);
}

TEST(StudyNoise, TooFewPointsGiveNaN) {
    EXPECT_TRUE(std::isnan(deviator_stress_noise(curve(3, 1, 1, 0, 1), 1.0)));
    EXPECT_FALSE(std::isnan(deviator_stress_noise(curve(4, 1, 1, 0, 1), 1e-9))) << "at least 4";
}
