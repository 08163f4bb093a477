// Particle size distributions (lab/grading): uniform-by-number sampling against the analytic mass
// grading, a tabulated grading curve reproduced by the sampled mass grading, malformed curves
// rejected, and the grading figures of hand-made sets.
#include "dempnm/core/error.hpp"
#include "dempnm/core/rng.hpp"
#include "dempnm/lab/grading.hpp"
#include "dempnm/lab/specimen.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using dempnm::InputError;
using dempnm::Rng;
using namespace dempnm::lab;

namespace {

constexpr double um = 1e-6;

// Diameters uniform by number in [a, b] have the mass CDF F(d) = (d⁴ − a⁴)/(b⁴ − a⁴) (mass ∝ d³
// times the constant number density, integrated), so the mass quantile q is
// d_q = (a⁴ + q (b⁴ − a⁴))^(1/4).
double uniform_mass_cdf(double d, double a, double b) {
    return (std::pow(d, 4) - std::pow(a, 4)) / (std::pow(b, 4) - std::pow(a, 4));
}
double uniform_mass_quantile(double q, double a, double b) {
    return std::pow(std::pow(a, 4) + q * (std::pow(b, 4) - std::pow(a, 4)), 0.25);
}

TEST(UniformGrading, StaysInRangeAndMatchesTheAnalyticMassGrading) {
    const double a = 11.7 * um, b = 34.5 * um; // the paper's grading
    Rng rng(42);
    const std::vector<double> d = sample_uniform_diameters(20000, a, b, rng);
    ASSERT_EQ(d.size(), 20000u);
    for (double x : d) {
        ASSERT_GE(x, a);
        ASSERT_LE(x, b);
    }
    const GradingFigures g = grading_figures(d);
    EXPECT_GE(g.d_min, a);
    EXPECT_LE(g.d_max, b);
    // 20,000 samples: the extremes come within 0.1 % of the range of its ends.
    EXPECT_LT(g.d_min, a + 1e-3 * (b - a));
    EXPECT_GT(g.d_max, b - 1e-3 * (b - a));
    // d50 = ((a⁴ + b⁴)/2)^(1/4) = 29.1 µm; the sample median's standard error is 0.06 µm here.
    const double d50 = uniform_mass_quantile(0.5, a, b);
    EXPECT_NEAR(d50, 29.11 * um, 0.01 * um);
    EXPECT_NEAR(g.d50, d50, 0.02 * d50);
    EXPECT_NEAR(g.d10, uniform_mass_quantile(0.1, a, b), 0.02 * g.d10);
    EXPECT_NEAR(g.d30, uniform_mass_quantile(0.3, a, b), 0.02 * g.d30);
    EXPECT_NEAR(g.d60, uniform_mass_quantile(0.6, a, b), 0.02 * g.d60);
    EXPECT_NEAR(g.uniformity, g.d60 / g.d10, 1e-12);
    EXPECT_NEAR(g.curvature, g.d30 * g.d30 / (g.d10 * g.d60), 1e-12);
    // The whole mass grading, not just its quantiles.
    for (double x = 14 * um; x < b; x += 4 * um)
        EXPECT_NEAR(percent_passing(d, x), 100.0 * uniform_mass_cdf(x, a, b), 1.5) << x;
    EXPECT_DOUBLE_EQ(percent_passing(d, b), 100.0);
    EXPECT_EQ(percent_passing(d, 0.99 * a), 0.0);
}

TEST(UniformGrading, SameSeedSameDiameters) {
    Rng r1(7), r2(7), r3(8);
    const auto a = sample_uniform_diameters(100, 1.0, 2.0, r1);
    const auto b = sample_uniform_diameters(100, 1.0, 2.0, r2);
    const auto c = sample_uniform_diameters(100, 1.0, 2.0, r3);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
}

TEST(UniformGrading, DegenerateRangeGivesOneSize) {
    Rng rng(1);
    const auto d = sample_uniform_diameters(50, 20 * um, 20 * um, rng);
    for (double x : d)
        EXPECT_EQ(x, 20 * um);
}

// A silt-like curve (by mass): 0 % at 10 µm, 25 % at 15 µm, 70 % at 25 µm, 100 % at 35 µm.
const std::vector<GradingPoint> silt_curve = {
    {10 * um, 0.0}, {15 * um, 25.0}, {25 * um, 70.0}, {35 * um, 100.0}};

TEST(GradingCurve, SampledMassGradingReproducesTheCurve) {
    Rng rng(3);
    const std::vector<double> d = sample_grading_curve(50000, silt_curve, rng);
    ASSERT_EQ(d.size(), 50000u);
    for (double x : d) {
        ASSERT_GE(x, silt_curve.front().diameter * (1 - 1e-12));
        ASSERT_LE(x, silt_curve.back().diameter * (1 + 1e-12));
    }
    // At the curve's points (the coarsest 30 % of the mass is ~2,700 spheres here: the sampling
    // error of a percent passing is below 1 point).
    for (const auto& p : silt_curve)
        EXPECT_NEAR(percent_passing(d, p.diameter), p.percent_passing, 2.0) << p.diameter;
    // Between points the curve is linear in log-diameter: at the geometric mean of two points the
    // percent passing is their arithmetic mean.
    for (std::size_t k = 0; k + 1 < silt_curve.size(); ++k) {
        const double dm = std::sqrt(silt_curve[k].diameter * silt_curve[k + 1].diameter);
        const double pm = 0.5 * (silt_curve[k].percent_passing + silt_curve[k + 1].percent_passing);
        EXPECT_NEAR(percent_passing(d, dm), pm, 2.0) << dm;
    }
    // d50 on the curve: ln d50 = ln 15 µm + (50 − 25)/(70 − 25) · ln(25/15).
    const double d50 = 15 * um * std::pow(25.0 / 15.0, 25.0 / 45.0); // 19.9 µm
    const GradingFigures g = grading_figures(d);
    EXPECT_NEAR(g.d50, d50, 0.03 * d50);
    EXPECT_LT(g.d10, g.d30);
    EXPECT_LT(g.d60, 25 * um);
    EXPECT_GT(g.d60, 15 * um);
}

TEST(GradingCurve, TwoPointCurveIsLogUniformByMass) {
    // 0 % at 10 µm, 100 % at 40 µm: F(d) = ln(d/10)/ln 4, so 50 % passes at 20 µm.
    const std::vector<GradingPoint> curve = {{10 * um, 0.0}, {40 * um, 100.0}};
    Rng rng(11);
    const auto d = sample_grading_curve(50000, curve, rng);
    EXPECT_NEAR(percent_passing(d, 20 * um), 50.0, 2.0);
    EXPECT_NEAR(grading_figures(d).d50, 20 * um, 0.03 * 20 * um);
}

TEST(GradingCurve, FlatSegmentHoldsNoMass) {
    // No mass between 20 and 30 µm.
    const std::vector<GradingPoint> curve = {
        {10 * um, 0.0}, {20 * um, 40.0}, {30 * um, 40.0}, {40 * um, 100.0}};
    Rng rng(5);
    const auto d = sample_grading_curve(20000, curve, rng);
    for (double x : d)
        EXPECT_FALSE(x > 20.000001 * um && x < 29.999999 * um) << x;
    EXPECT_NEAR(percent_passing(d, 25 * um), 40.0, 2.0);
}

void expect_rejected(const std::vector<GradingPoint>& curve, const std::string& why) {
    Rng rng(1);
    EXPECT_THROW((void)sample_grading_curve(10, curve, rng), InputError) << why;
}

TEST(GradingCurve, MalformedCurvesAreInputErrors) {
    expect_rejected({}, "no points");
    expect_rejected({{10 * um, 0.0}}, "one point");
    expect_rejected({{10 * um, 5.0}, {20 * um, 100.0}}, "does not start at 0 %");
    expect_rejected({{10 * um, 0.0}, {20 * um, 95.0}}, "does not end at 100 %");
    expect_rejected({{20 * um, 0.0}, {10 * um, 100.0}}, "diameters decrease");
    expect_rejected({{10 * um, 0.0}, {10 * um, 100.0}}, "repeated diameter");
    expect_rejected({{10 * um, 0.0}, {20 * um, 60.0}, {30 * um, 50.0}, {40 * um, 100.0}},
                    "percent passing decreases");
    expect_rejected({{-10 * um, 0.0}, {20 * um, 100.0}}, "negative diameter");
    expect_rejected({{0.0, 0.0}, {20 * um, 100.0}}, "zero diameter");
    expect_rejected({{10 * um, 0.0}, {20 * um, 120.0}}, "percent above 100");
    expect_rejected({{10 * um, -1.0}, {20 * um, 100.0}}, "negative percent");
    expect_rejected({{10 * um, 0.0}, {NAN, 50.0}, {20 * um, 100.0}}, "NaN diameter");
    expect_rejected({{10 * um, 0.0}, {15 * um, NAN}, {20 * um, 100.0}}, "NaN percent");
}

class GradingCurveFile : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("dempnm_grading_test_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string write(const std::string& text) {
        const fs::path p = dir_ / "curve.csv";
        std::ofstream(p, std::ios::binary) << text;
        return p.string();
    }
    /// The message of the InputError that reading `text` throws ("" if none).
    std::string error_of(const std::string& text) {
        const std::string path = write(text);
        try {
            (void)read_grading_curve(path);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    }
    fs::path dir_;
};

TEST_F(GradingCurveFile, ReadsAValidCurve) {
    const auto curve = read_grading_curve(
        write("diameter_m,percent_passing\n1e-5,0\n\n1.5e-5,25\n2.5e-5,70\r\n3.5e-5,100\n"));
    ASSERT_EQ(curve.size(), 4u);
    EXPECT_EQ(curve[1].diameter, 1.5e-5);
    EXPECT_EQ(curve[2].percent_passing, 70.0);
    EXPECT_EQ(curve[3].diameter, 3.5e-5);
}

TEST_F(GradingCurveFile, ErrorsNameTheFileAndLine) {
    const std::string path = (dir_ / "curve.csv").string();
    std::string msg = error_of("d,p\n1e-5,0\n");
    EXPECT_NE(msg.find(path + ":1:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("diameter_m,percent_passing"), std::string::npos) << msg;
    msg = error_of("diameter_m,percent_passing\n1e-5,0\n2e-5;100\n");
    EXPECT_NE(msg.find(path + ":3:"), std::string::npos) << msg;
    msg = error_of("diameter_m,percent_passing\n1e-5,0\nabc,100\n");
    EXPECT_NE(msg.find(path + ":3:"), std::string::npos) << msg;
    // A well-formed file whose curve is malformed: the file is named with the reason.
    msg = error_of("diameter_m,percent_passing\n1e-5,0\n2e-5,90\n");
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("100 %"), std::string::npos) << msg;
    // Trailing text after the two numbers is not silently dropped.
    msg = error_of("diameter_m,percent_passing\n1e-5,0\n2e-5,100abc\n");
    EXPECT_NE(msg.find(path + ":3:"), std::string::npos) << msg;
    msg = error_of("diameter_m,percent_passing\n1e-5,0,7\n2e-5,100\n");
    EXPECT_NE(msg.find(path + ":2:"), std::string::npos) << msg;
    msg = error_of("");
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    try {
        (void)read_grading_curve((dir_ / "missing.csv").string());
        ADD_FAILURE() << "a missing file must be an InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("missing.csv"), std::string::npos) << e.what();
    }
}

// Grading figures follow the percent-passing curve through the points (d_k, % of the mass in
// spheres of diameter <= d_k), sorted by diameter and interpolated linearly.
TEST(GradingFigures, HandMadeSet) {
    // Masses ∝ d³: 1, 8, 27 (total 36); passing 100/36 % at 1 µm, 900/36 = 25 % at 2 µm, 100 % at
    // 3 µm. d10: 1 + (10 − 2.78)/(25 − 2.78) = 1.325 µm; d30 = 2 + (30 − 25)/75 = 2.0667 µm;
    // d50 = 2 + 25/75 = 2.3333 µm; d60 = 2 + 35/75 = 2.4667 µm.
    const GradingFigures g = grading_figures({3 * um, 1 * um, 2 * um}); // any order
    EXPECT_NEAR(g.d10, 1.325 * um, 1e-9 * um);
    EXPECT_NEAR(g.d30, (2.0 + 5.0 / 75.0) * um, 1e-9 * um);
    EXPECT_NEAR(g.d50, (2.0 + 25.0 / 75.0) * um, 1e-9 * um);
    EXPECT_NEAR(g.d60, (2.0 + 35.0 / 75.0) * um, 1e-9 * um);
    EXPECT_NEAR(g.uniformity, g.d60 / g.d10, 1e-12);
    EXPECT_NEAR(g.curvature, g.d30 * g.d30 / (g.d10 * g.d60), 1e-12);
    EXPECT_EQ(g.d_min, 1 * um);
    EXPECT_EQ(g.d_max, 3 * um);
    EXPECT_NEAR(percent_passing({1 * um, 2 * um, 3 * um}, 2 * um), 25.0, 1e-12);
    EXPECT_NEAR(percent_passing({1 * um, 2 * um, 3 * um}, 2.5 * um), 25.0, 1e-12);
    EXPECT_EQ(percent_passing({1 * um, 2 * um, 3 * um}, 0.5 * um), 0.0);
}

TEST(GradingFigures, OneSizeIsPerfectlyUniform) {
    const GradingFigures g = grading_figures(std::vector<double>(17, 20 * um));
    EXPECT_EQ(g.d10, 20 * um);
    EXPECT_EQ(g.d30, 20 * um);
    EXPECT_EQ(g.d50, 20 * um);
    EXPECT_EQ(g.d60, 20 * um);
    EXPECT_EQ(g.uniformity, 1.0);
    EXPECT_EQ(g.curvature, 1.0);
    EXPECT_EQ(g.d_min, 20 * um);
    EXPECT_EQ(g.d_max, 20 * um);
}

TEST(GradingFigures, MassDominatedByTheCoarseFraction) {
    // 1,000 spheres of 1 µm (mass 1,000) and one of 20 µm (mass 8,000): 11.1 % of the mass passes
    // 1 µm, so d10 = 1 µm while d30 … d60 lie between 1 and 20 µm, in increasing order.
    std::vector<double> d(1000, 1 * um);
    d.push_back(20 * um);
    const GradingFigures g = grading_figures(d);
    EXPECT_EQ(g.d10, 1 * um);
    EXPECT_GT(g.d30, 1 * um);
    EXPECT_LT(g.d30, g.d50);
    EXPECT_LT(g.d50, g.d60);
    EXPECT_LT(g.d60, 20 * um);
    EXPECT_NEAR(percent_passing(d, 1 * um), 100.0 / 9.0, 1e-9);
}

TEST(GradingFigures, EmptySetGivesZeros) {
    const GradingFigures g = grading_figures({});
    EXPECT_EQ(g.d50, 0.0);
    EXPECT_EQ(g.d_max, 0.0);
    EXPECT_EQ(percent_passing({}, 1.0), 0.0);
}

/// Standard error of the mass fraction passing d in a sample (delta method, plug-in): the
/// mass-weighted indicator mean has variance Σ w² (1{x ≤ d} − F)² / (Σ w)², w = x³.
double passing_standard_error(const std::vector<double>& x, double d) {
    double sw = 0.0, below = 0.0;
    for (double v : x) {
        sw += v * v * v;
        if (v <= d) below += v * v * v;
    }
    const double f = below / sw;
    double var = 0.0;
    for (double v : x) {
        const double w = v * v * v, t = (v <= d ? 1.0 : 0.0) - f;
        var += w * w * t * t;
    }
    return 100.0 * std::sqrt(var) / sw;
}

// Each range distribution reproduces its analytic by-mass curve: percent passing (d⁴ − a⁴)/(b⁴ − a⁴)
// (uniform by number), (d − a)/(b − a) (uniform by mass), ln(d/a)/ln(b/a) (log-uniform by mass),
// within four standard errors of the sampled mass fraction at every quarter of the range; every
// diameter lies in [a, b].
TEST(RangeGrading, SampledMassCurveFollowsTheAnalyticCurve) {
    const double a = 11.7 * um, b = 34.5 * um;
    for (auto g : {RangeGrading::uniform_by_number, RangeGrading::uniform_by_mass,
                   RangeGrading::log_uniform_by_mass}) {
        Rng rng(5);
        const std::vector<double> d = sample_range_grading(20000, g, a, b, rng);
        EXPECT_GE(*std::min_element(d.begin(), d.end()), a);
        EXPECT_LE(*std::max_element(d.begin(), d.end()), b);
        for (double q : {0.25, 0.5, 0.75}) {
            const double x = a + q * (b - a);
            EXPECT_NEAR(percent_passing(d, x), range_grading_passing(g, a, b, x),
                        4.0 * passing_standard_error(d, x))
                << range_grading_name(g) << " at " << x;
        }
        EXPECT_EQ(range_grading(range_grading_name(g)), g);
    }
    // The analytic curves themselves: ends and midpoints.
    EXPECT_EQ(range_grading_passing(RangeGrading::uniform_by_mass, a, b, a), 0.0);
    EXPECT_EQ(range_grading_passing(RangeGrading::uniform_by_mass, a, b, b), 100.0);
    EXPECT_NEAR(range_grading_passing(RangeGrading::uniform_by_mass, a, b, 0.5 * (a + b)), 50.0, 1e-12);
    EXPECT_NEAR(range_grading_passing(RangeGrading::log_uniform_by_mass, a, b, std::sqrt(a * b)),
                50.0, 1e-12);
}

// uniform_by_number is the paper's default and draws exactly what it drew before the choice
// existed (same specimens for the same seed).
TEST(RangeGrading, UniformByNumberIsTheOldSampler) {
    Rng r1(9), r2(9);
    EXPECT_EQ(sample_range_grading(500, RangeGrading::uniform_by_number, 1.0, 2.0, r1),
              sample_uniform_diameters(500, 1.0, 2.0, r2));
}

TEST(RangeGrading, UnknownNameIsAClearError) {
    try {
        (void)range_grading("gap_graded");
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("specimen.grading"), std::string::npos) << msg;
        EXPECT_NE(msg.find("gap_graded"), std::string::npos) << msg;
        EXPECT_NE(msg.find("uniform_by_mass"), std::string::npos) << msg;
    }
}

} // namespace
