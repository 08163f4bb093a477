// Peak, critical state and dilatancy of a triaxial curve (lab::triaxial_figures) on synthetic
// curves whose answers are known: the windowed peak of a noisy curve recovers the smooth curve's
// peak while the raw largest row overstates it by the noise; peak_window = 0 is the raw peak; the
// critical state is the mean over the last window; the dilatancy of ε_v = −0.5 ε_a is 0.5.
#include "dempnm/lab/triaxial.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace dempnm::lab;

namespace {

/// q = 40 kPa · (1 − (ε − 0.02)² / 0.02²) up to its peak at 2 %, then 40 − 200 kPa · (ε − 0.02),
/// with ± `noise` alternating row by row; σ3 = 10 kPa; ε_v = −0.5 ε_a. Rows every 0.001.
std::vector<TriaxialRow> curve(double noise) {
    std::vector<TriaxialRow> rows;
    for (int k = 0; k <= 100; ++k) {
        TriaxialRow r;
        r.step = k;
        r.axial_strain = 0.001 * k;
        const double e = r.axial_strain;
        const double smooth =
            e <= 0.02 ? 40e3 * (1.0 - std::pow((e - 0.02) / 0.02, 2)) : 40e3 - 200e3 * (e - 0.02);
        r.deviator_stress = smooth + (k % 2 == 0 ? noise : -noise);
        r.radial_stress = 10e3;
        r.axial_stress = r.radial_stress + r.deviator_stress;
        r.volumetric_strain = -0.5 * e;
        r.void_ratio = 0.6 + 0.5 * e;
        rows.push_back(r);
    }
    return rows;
}

} // namespace

TEST(TriaxialFigures, WindowedPeakRemovesTheNoiseBias) {
    const double noise = 5e3;
    const auto f = triaxial_figures(curve(noise), 0.01, 0.005);
    // The window of ± 2.5 rows holds 5 rows (3 of one sign, 2 of the other): its mean carries
    // noise / 5 at most, and the smooth curve falls by at most 40 kPa · (0.002/0.02)² about the
    // peak.
    EXPECT_NEAR(f.peak.deviator_stress, 40e3, noise / 5 + 1e3);
    EXPECT_EQ(f.peak_rows, 5);
    EXPECT_NEAR(f.peak.axial_strain, 0.02, 0.0025);
    // The raw largest row is the peak plus the noise.
    EXPECT_NEAR(f.raw_peak.deviator_stress, 40e3 + noise, 1.0);
    EXPECT_GT(f.raw_peak.deviator_stress, f.peak.deviator_stress + 0.5 * noise);
    // φ′ from the window's σ1 / σ3.
    const double s1 = f.peak.axial_stress, s3 = f.peak.radial_stress;
    EXPECT_NEAR(f.peak_friction_deg, std::asin((s1 - s3) / (s1 + s3)) * 180.0 / M_PI, 1e-9);
}

TEST(TriaxialFigures, ZeroPeakWindowIsTheRawPeak) {
    const auto f = triaxial_figures(curve(5e3), 0.01, 0.0);
    EXPECT_EQ(f.peak.deviator_stress, f.raw_peak.deviator_stress);
    EXPECT_EQ(f.peak_rows, 1);
}

TEST(TriaxialFigures, CriticalStateIsTheMeanOverTheLastWindow) {
    const auto f = triaxial_figures(curve(0.0), 0.0105, 0.005);
    // The last 1 %: rows 0.090 ... 0.100 (11 rows), q linear in ε: the mean is q at 0.095.
    EXPECT_NEAR(f.critical.deviator_stress, 40e3 - 200e3 * (0.095 - 0.02), 1e-6);
    EXPECT_NEAR(f.critical.axial_strain, 0.095, 1e-12);
    EXPECT_NEAR(f.critical.void_ratio, 0.6 + 0.5 * 0.095, 1e-12);
    EXPECT_NEAR(f.max_dilatancy, 0.5, 1e-9);
}
