// SWRC analysis (tangent construction, van Genuchten fit) against curves with known answers, and
// the swrc settings' validation.
#include "dempnm/core/error.hpp"
#include "dempnm/io/config.hpp"
#include "dempnm/lab/swrc.hpp"
#include "dempnm/lab/swrc_analysis.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <string>

namespace dempnm::lab {
namespace {

std::string error_of(const std::string& toml) {
    try {
        ParamSet p(swrc_schema());
        io::read_case_text(toml, "case.toml", p);
        swrc_settings(p);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// S_r = 1 up to 10 kPa, linear in log10 s down to 0.2 at 100 kPa, flat beyond: the steepest
// tangent is that segment, so the construction returns its kinks exactly.
TEST(SwrcAnalysis, TangentConstructionOnAPiecewiseLogLinearCurve) {
    std::vector<double> s, sr;
    for (int k = 0; k <= 60; ++k) {
        const double x = 3.0 + 3.0 * k / 60.0; // 1 kPa .. 1 MPa
        s.push_back(std::pow(10.0, x));
        sr.push_back(x <= 4.0 ? 1.0 : x >= 5.0 ? 0.2 : 1.0 - 0.8 * (x - 4.0));
    }
    const auto t = tangent_construction(s, sr, 1.0, 0.2);
    ASSERT_TRUE(t.ok);
    EXPECT_NEAR(t.slope, -0.8, 1e-9);
    EXPECT_NEAR(t.air_entry_suction, 1e4, 1e-6 * 1e4);
    EXPECT_NEAR(t.residual_suction, 1e5, 1e-6 * 1e5);
    // S_r = 0.94 lies half way (in log s) between the points at 10^4.05 (0.96) and 10^4.1 (0.92).
    EXPECT_NEAR(suction_at_saturation(s, sr, 0.94, false), std::pow(10.0, 4.075), 1e-6 * 1e4);
    // As a staircase the answer is the first point at or below the target.
    EXPECT_NEAR(suction_at_saturation(s, sr, 0.94, true), std::pow(10.0, 4.1), 1e-6 * 1e4);
    EXPECT_TRUE(std::isnan(suction_at_saturation(s, sr, 0.1, false)));
}

TEST(SwrcAnalysis, VanGenuchtenFitRecoversItsParameters) {
    const double alpha = 1.0 / 20e3, n = 4.0, res = 0.15;
    std::vector<double> s, sr;
    for (int k = 0; k <= 80; ++k) {
        s.push_back(1e3 * std::pow(1e3, k / 80.0));
        sr.push_back(van_genuchten(s.back(), alpha, n, res));
    }
    const auto fit = fit_van_genuchten(s, sr);
    ASSERT_TRUE(fit.ok);
    EXPECT_NEAR(fit.alpha, alpha, 1e-4 * alpha);
    EXPECT_NEAR(fit.n, n, 1e-4 * n);
    EXPECT_NEAR(fit.residual, res, 1e-4);
    EXPECT_GT(fit.r_squared, 1.0 - 1e-10);
    // van Genuchten's own closed forms.
    EXPECT_DOUBLE_EQ(van_genuchten(0.0, alpha, n, res), 1.0);
    EXPECT_NEAR(van_genuchten(1.0 / alpha, alpha, n, res),
                res + (1 - res) * std::pow(2.0, -(1 - 1 / n)), 1e-15);
}

TEST(SwrcSettings, DefaultsAreThePapersTest) {
    ParamSet p(swrc_schema());
    const auto s = swrc_settings(p);
    EXPECT_DOUBLE_EQ(s.network.surface_tension, 0.0728);
    EXPECT_EQ(s.network.contact_angle, 0.0);
    EXPECT_EQ(s.network.entry_pressure, pnm::EntryPressureMethod::msp);
    EXPECT_EQ(s.air_faces, 1u << pnm::top_wall(2));
    EXPECT_EQ(s.water_faces, 1u << pnm::bottom_wall(2));
    EXPECT_TRUE(s.trapping);
    EXPECT_TRUE(s.events);
    EXPECT_FALSE(s.include_boundary_pores);
    EXPECT_FALSE(s.specimen_given);
}

TEST(SwrcSettings, ParsesSpecimensPathsAndReservoirs) {
    ParamSet p(swrc_schema());
    io::read_case_text("[specimen]\ncylinder = \"0, 0, 1e-3, 0, 2e-3\"\naxis = \"y\"\n"
                       "[path]\nmode = \"steps\"\nsuctions = \"1e3, 5e3,20e3 , 10e3\"\n"
                       "[reservoir]\nair = \"top+sides\"\nwater = \"bottom\"\n",
                       "case.toml", p);
    const auto s = swrc_settings(p);
    EXPECT_EQ(s.specimen.shape, pnm::SpecimenShape::cylinder);
    EXPECT_EQ(s.specimen.axis, 1);
    EXPECT_DOUBLE_EQ(s.specimen.radius, 1e-3);
    EXPECT_EQ(s.suctions, (std::vector<double>{1e3, 5e3, 20e3, 10e3}));
    EXPECT_FALSE(s.events);
    EXPECT_EQ(s.air_faces, (1u << pnm::top_wall(1)) | pnm::side_faces(1));
    EXPECT_EQ(s.water_faces, 1u << pnm::bottom_wall(1));
}

TEST(SwrcSettings, MistakesAreNamed) {
    EXPECT_NE(error_of("[specimen]\nbox = \"0,0,0,1,1\"\n").find("expected 6"), std::string::npos);
    EXPECT_NE(error_of("[specimen]\nbox = \"0,0,0,1,1,x\"\n").find("'x'"), std::string::npos);
    EXPECT_NE(
        error_of("[specimen]\nbox = \"0,0,0,1,1,1\"\ncylinder = \"0,0,1,0,1\"\n").find("both"),
        std::string::npos);
    EXPECT_NE(error_of("[reservoir]\nair = \"roof\"\n").find("'roof'"), std::string::npos);
    EXPECT_NE(error_of("[reservoir]\nair = \"top\"\nwater = \"top\"\n").find("share"),
              std::string::npos);
    EXPECT_NE(error_of("[reservoir]\nwater = \"none\"\n").find("trapped"), std::string::npos);
    EXPECT_NE(error_of("[path]\nmode = \"steps\"\n").find("path.suctions"), std::string::npos);
    EXPECT_NE(error_of("[path]\nsuctions = \"1e3\"\n").find("path.mode"), std::string::npos);
    EXPECT_NE(error_of("[fluid]\ncontact_angle_deg = 20.0\n").find("MS-P"), std::string::npos);
    // Unknown keys and wrong ranges are found by the TOML reader, with file and line.
    EXPECT_NE(error_of("[fluid]\nsurface_tensoin = 0.07\n").find("case.toml:2"), std::string::npos);
    EXPECT_NE(error_of("\n[fluid]\nsurface_tension = -1.0\n").find("case.toml:3"),
              std::string::npos);
}

} // namespace
} // namespace dempnm::lab
