// χ of Bishop's effective stress from triaxial figures (lab/chi_analysis): from contact stresses
// and from peak strength on synthetic tests whose χ is known by construction, and the power-law
// fit χ = (s_e/s)^Ω recovering Ω exactly from exact data and within its standard error from noisy
// data; the ascending part of the strength–suction curve and the suction of the largest strength.
#include "dempnm/core/rng.hpp"
#include "dempnm/lab/chi_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace dempnm::lab;

namespace {
constexpr double kPa = 1e3;
constexpr double pi = 3.14159265358979323846;
} // namespace

TEST(ChiAnalysis, FromContactStress) {
    // σ'_r = σ_net + χ s with χ = 0.7, s = 40 kPa, σ_net = 10 kPa: σ'_r = 38 kPa.
    EXPECT_NEAR(chi_from_contact_stress(38 * kPa, 10 * kPa, 40 * kPa), 0.7, 1e-14);
    EXPECT_TRUE(std::isnan(chi_from_contact_stress(12 * kPa, 10 * kPa, 0.0)));
}

TEST(ChiAnalysis, FrictionAngleAndFlowFactor) {
    // φ' = 30°: N_φ = 3, so q = (N_φ − 1) σ3 = 2 σ3 and sin φ = 2σ3/(2σ3 + 2σ3) = 1/2.
    EXPECT_NEAR(flow_factor(pi / 6), 3.0, 1e-12);
    EXPECT_NEAR(friction_angle(20 * kPa, 10 * kPa), pi / 6, 1e-12);
}

TEST(ChiAnalysis, FromStrengthOfSyntheticTests) {
    // Synthetic tests obeying σ'3 = σ_net + χ s and q = (N_φ − 1) σ'3 with φ' = 25°, χ known.
    const double phi = 25.0 * pi / 180.0, n_phi = flow_factor(phi), sigma = 10 * kPa;
    const std::vector<double> s{0, 20 * kPa, 40 * kPa, 80 * kPa}, chi{1, 0.9, 0.6, 0.35};
    std::vector<StudyTestFigures> tests;
    for (std::size_t i = 0; i < s.size(); ++i) {
        StudyTestFigures t;
        t.suction = s[i];
        t.peak_deviator_stress = (n_phi - 1.0) * (sigma + chi[i] * s[i]);
        t.consolidation_contact_radial_stress = sigma + 0.5 * chi[i] * s[i];
        t.peak_contact_radial_stress = sigma + chi[i] * s[i];
        t.critical_contact_radial_stress = sigma + 2.0 * chi[i] * s[i];
        tests.push_back(t);
    }
    const StudyAnalysis a = analyse_study(tests, sigma, 20 * kPa);
    EXPECT_NEAR(a.saturated_friction_angle, phi, 1e-12);
    EXPECT_NEAR(a.flow_factor, n_phi, 1e-12);
    EXPECT_TRUE(std::isnan(a.chi_strength[0]));
    for (std::size_t i = 1; i < s.size(); ++i) {
        EXPECT_NEAR(a.chi_strength[i], chi[i], 1e-12) << i;
        EXPECT_NEAR(a.chi_peak[i], chi[i], 1e-12) << i;
        EXPECT_NEAR(a.chi_consolidation[i], 0.5 * chi[i], 1e-12) << i;
        EXPECT_NEAR(a.chi_critical[i], 2.0 * chi[i], 1e-12) << i;
    }
    // χ s = 18, 24, 28 kPa: the strength keeps rising, the largest at 80 kPa.
    EXPECT_EQ(a.suction_of_max_peak_strength, 80 * kPa);
    EXPECT_EQ(a.fit.min_suction, 20 * kPa);
    EXPECT_EQ(a.fit.max_suction, 80 * kPa);
    EXPECT_EQ(a.fit.used, (std::vector<std::size_t>{2, 3})); // s > s_e only
}

TEST(ChiAnalysis, FitRecoversOmegaFromExactData) {
    const double s_e = 20 * kPa, omega = 0.55;
    std::vector<double> s, chi;
    for (double v : {25.0, 30.0, 40.0, 50.0, 70.0}) {
        s.push_back(v * kPa);
        chi.push_back(std::pow(s_e / (v * kPa), omega));
    }
    const PowerLawFit f = fit_power_law(s, chi, s_e, 0.0, 1e9);
    ASSERT_TRUE(f.ok);
    EXPECT_NEAR(f.omega, omega, 1e-12);
    EXPECT_NEAR(f.r2, 1.0, 1e-12);
    EXPECT_LT(f.omega_std_error, 1e-12);
    EXPECT_EQ(f.used.size(), 5u);
    // The range limits the points used.
    const PowerLawFit g = fit_power_law(s, chi, s_e, 30 * kPa, 50 * kPa);
    EXPECT_EQ(g.used, (std::vector<std::size_t>{1, 2, 3}));
    EXPECT_NEAR(g.omega, omega, 1e-12);
}

TEST(ChiAnalysis, FitWithinItsErrorFromNoisyData) {
    // ln χ = Ω ln(s_e/s) + ε, ε uniform in ±0.05 (σ = 0.029): over 200 seeds the fitted Ω lies
    // within 2 standard errors of the true value in about 95 % of the fits (at least 85 % here)
    // and within 4 in every one.
    const double s_e = 20 * kPa, omega = 0.55;
    int within2 = 0;
    const int runs = 200;
    for (int seed = 1; seed <= runs; ++seed) {
        dempnm::Rng rng(static_cast<std::uint64_t>(seed));
        std::vector<double> s, chi;
        for (double v = 22.0; v <= 100.0; v += 6.0) {
            s.push_back(v * kPa);
            chi.push_back(std::pow(s_e / (v * kPa), omega) * std::exp(rng.uniform(-0.05, 0.05)));
        }
        const PowerLawFit f = fit_power_law(s, chi, s_e, 0.0, 1e9);
        ASSERT_TRUE(f.ok);
        ASSERT_GT(f.omega_std_error, 0.0);
        const double z = std::abs(f.omega - omega) / f.omega_std_error;
        EXPECT_LT(z, 4.0) << seed;
        within2 += z < 2.0;
        EXPECT_GT(f.r2, 0.9) << seed;
    }
    EXPECT_GE(within2, runs * 85 / 100);
}

TEST(ChiAnalysis, FitLeavesOutNonPositiveChiAndEmptyRanges) {
    const std::vector<double> s{30 * kPa, 40 * kPa}, chi{-0.1, 0.5};
    const PowerLawFit f = fit_power_law(s, chi, 20 * kPa, 0.0, 1e9);
    ASSERT_TRUE(f.ok);
    EXPECT_EQ(f.used, (std::vector<std::size_t>{1}));
    EXPECT_NE(f.note.find("left out"), std::string::npos);
    EXPECT_TRUE(std::isnan(f.r2));
    EXPECT_FALSE(fit_power_law(s, chi, 50 * kPa, 0.0, 1e9).ok);
    EXPECT_FALSE(fit_power_law(s, chi, 0.0, 0.0, 1e9).ok);
}

TEST(ChiAnalysis, AscendingRangeAndMaximum) {
    // Peak strength rising to 40 kPa, then falling (the paper's trend).
    const std::vector<double> s{0, 10e3, 20e3, 30e3, 40e3, 60e3, 100e3};
    const std::vector<double> q{20e3, 30e3, 38e3, 44e3, 46e3, 40e3, 35e3};
    EXPECT_EQ(index_of_max(q), 4u);
    const auto r = ascending_range(s, q, 20e3);
    EXPECT_EQ(r.first, 20e3);
    EXPECT_EQ(r.second, 40e3);
    EXPECT_NEAR(khalili_chi(40e3, 20e3), std::pow(0.5, 0.55), 1e-15);
    EXPECT_EQ(khalili_chi(10e3, 20e3), 1.0);
}
