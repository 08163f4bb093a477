// End-to-end SWRC runs on a random packing of 1500 spheres with the paper's grading: physical
// invariants and scaling laws of the curve, and the files a run writes.
#include "dempnm/core/error.hpp"
#include "dempnm/lab/swrc.hpp"
#include "dempnm/lab/swrc_test_packing.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <string>

namespace dempnm::lab {
namespace {

const TestPacking& packing() {
    static const TestPacking p = [] {
        TestPackingOptions o;
        o.count = 1500;
        o.porosity = 0.42;
        o.seed = 5;
        o.growth_stages = 8; // a quick packing is enough here
        o.sweeps_per_stage = 20;
        return generate_test_packing(o);
    }();
    return p;
}

SwrcSettings settings() {
    ParamSet p(swrc_schema());
    SwrcSettings s = swrc_settings(p);
    s.specimen = packing().specimen;
    s.specimen_given = true;
    s.vtk_steps = 0;
    return s;
}

const SwrcResult& events_run() {
    static const SwrcResult r = [] {
        SwrcSettings s = settings();
        s.imbibition = true;
        return run_swrc(packing().centres, packing().radii, s);
    }();
    return r;
}

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

TEST(PnmSwrc, PrimaryDrainageStaircaseIsMonotoneAndBounded) {
    const auto& r = events_run();
    ASSERT_GT(r.curve.size(), 50u);
    double min_pe = 1e300;
    for (std::size_t t = 0; t < r.network.throat_count(); ++t)
        min_pe = std::min(min_pe, r.network.throat_entry_pressure[t]);
    bool wetting = false;
    for (std::size_t k = 1; k < r.curve.size(); ++k) {
        const auto& a = r.curve[k - 1];
        const auto& b = r.curve[k];
        if (!b.drying) {
            wetting = true;
            EXPECT_LE(b.suction, a.suction);
            EXPECT_GE(b.degree_of_saturation, a.degree_of_saturation);
        } else {
            ASSERT_FALSE(wetting) << "one drying branch, then one wetting branch";
            EXPECT_GT(b.suction, a.suction);
            EXPECT_LE(b.degree_of_saturation, a.degree_of_saturation);
            // Air reaches an interior pore only through a throat it can enter.
            if (b.degree_of_saturation < 1.0) {
                EXPECT_GE(b.suction, min_pe);
            }
        }
    }
    EXPECT_TRUE(wetting);
    const auto& a = r.analysis;
    EXPECT_GT(a.residual_saturation, 0.0); // trapped water
    EXPECT_LT(a.residual_saturation, 0.6);
    ASSERT_TRUE(a.tangent.ok);
    EXPECT_LT(a.tangent.air_entry_suction, a.tangent.inflection_suction);
    EXPECT_LT(a.tangent.inflection_suction, a.tangent.residual_suction);
    EXPECT_LE(a.tangent.residual_suction, 1.5 * a.max_drying_suction);
    EXPECT_GT(a.van_genuchten.r_squared, 0.95);
    // Main wetting curve ends below S_r = 1 (trapped air) and above the residual state.
    EXPECT_LT(r.curve.back().degree_of_saturation, 1.0);
    EXPECT_GT(r.curve.back().degree_of_saturation, a.residual_saturation);
}

// Young–Laplace scaling: entry pressures go like γ/r, so a packing k times larger drains at
// suctions k times smaller, and twice the surface tension doubles every suction, with the same
// degrees of saturation.
TEST(PnmSwrc, CurveScalesWithSizeAndSurfaceTension) {
    const auto& base = events_run();
    const double k = 2.0;
    std::vector<Vec3> c = packing().centres;
    std::vector<double> rad = packing().radii;
    for (auto& x : c)
        x *= k;
    for (auto& x : rad)
        x *= k;
    SwrcSettings s = settings();
    s.imbibition = true;
    s.specimen.box_min *= k;
    s.specimen.box_max *= k;
    const auto big = run_swrc(c, rad, s);
    SwrcSettings g = settings();
    g.imbibition = true;
    g.network.surface_tension *= 2.0;
    const auto strong = run_swrc(packing().centres, packing().radii, g);
    ASSERT_EQ(big.curve.size(), base.curve.size());
    ASSERT_EQ(strong.curve.size(), base.curve.size());
    for (std::size_t i = 0; i < base.curve.size(); ++i) {
        EXPECT_NEAR(big.curve[i].suction * k, base.curve[i].suction, 1e-9 * base.curve[i].suction);
        EXPECT_NEAR(strong.curve[i].suction, 2.0 * base.curve[i].suction,
                    1e-9 * base.curve[i].suction);
        EXPECT_NEAR(big.curve[i].degree_of_saturation, base.curve[i].degree_of_saturation, 1e-9);
        EXPECT_EQ(strong.curve[i].degree_of_saturation, base.curve[i].degree_of_saturation);
    }
}

// The inscribed-circle entry pressure 2γ/r_ins exceeds the MS-P one γ/r_MSP wherever
// r_MSP > r_ins/2 (all throats of model-brief §1.4's table): the curve moves to higher suctions.
TEST(PnmSwrc, InscribedCircleEntryIsHarderThanMsp) {
    const auto& msp = events_run();
    std::size_t above_half = 0;
    for (std::size_t t = 0; t < msp.network.throat_count(); ++t)
        above_half +=
            msp.network.throat_msp_radius[t] > 0.5 * msp.network.throat_inscribed_radius[t];
    EXPECT_EQ(above_half, msp.network.throat_count());
    SwrcSettings s = settings();
    s.network.entry_pressure = pnm::EntryPressureMethod::inscribed;
    const auto ins = run_swrc(packing().centres, packing().radii, s);
    EXPECT_GT(ins.analysis.suction_at_sr_095, msp.analysis.suction_at_sr_095);
    EXPECT_GT(ins.analysis.tangent.air_entry_suction, msp.analysis.tangent.air_entry_suction);
}

// Pressure steps through the event curve's suctions land on the event curve.
TEST(PnmSwrc, StepsLandOnTheEventStaircase) {
    const auto& ev = events_run();
    SwrcSettings s = settings();
    s.events = false;
    std::size_t n_dry = 0;
    while (n_dry < ev.curve.size() && ev.curve[n_dry].drying)
        ++n_dry;
    for (std::size_t i = 1; i < n_dry; i += n_dry / 25)
        s.suctions.push_back(ev.curve[i].suction);
    const auto st = run_swrc(packing().centres, packing().radii, s);
    std::size_t checked = 0;
    for (std::size_t i = 1; i < st.curve.size(); ++i) {
        const double s_i = st.curve[i].suction;
        const auto it = std::find_if(ev.curve.begin(), ev.curve.end(),
                                     [&](const SwrcPoint& p) { return p.suction == s_i; });
        ASSERT_NE(it, ev.curve.end());
        EXPECT_NEAR(st.curve[i].degree_of_saturation, it->degree_of_saturation, 1e-12);
        ++checked;
    }
    EXPECT_GT(checked, 10u);
}

TEST(PnmSwrc, WritesItsFiles) {
    SwrcSettings s = settings();
    s.events = false;
    s.suctions = {5e3, 15e3, 25e3, 40e3, 80e3, 20e3, 0.0};
    s.vtk_steps = 3;
    const auto r = run_swrc(packing().centres, packing().radii, s);
    const auto dir = std::filesystem::temp_directory_path() / "dempnm_pnm_swrc_test";
    std::filesystem::remove_all(dir);
    ParamSet params(swrc_schema());
    write_swrc_results(r, s, params, dir, packing().centres);
    const std::string csv = slurp(dir / "swrc.csv");
    EXPECT_EQ(csv.rfind("suction_Pa,degree_of_saturation,branch", 0), 0u);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 1 + 7);
    EXPECT_NE(csv.find(",wetting,"), std::string::npos);
    const std::string summary = slurp(dir / "summary.json");
    for (const char* key : {"\"hidden_spheres\"", "\"boundary_pores\"", "\"air_entry_suction_Pa\"",
                            "\"residual_suction_Pa\"", "\"van_genuchten\"", "\"r_squared\"",
                            "\"network_interior\"", "\"triangulation_s\""})
        EXPECT_NE(summary.find(key), std::string::npos) << key;
    const std::string pores = slurp(dir / "pores.csv");
    EXPECT_EQ(static_cast<std::size_t>(std::count(pores.begin(), pores.end(), '\n')),
              r.network.pore_count() + 1);
    const std::string throats = slurp(dir / "throats.csv");
    EXPECT_EQ(static_cast<std::size_t>(std::count(throats.begin(), throats.end(), '\n')),
              r.network.throat_count() + 1);
    const std::string pvd = slurp(dir / "pores.pvd");
    for (int k = 0; k < 3; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "pores_%04d.vtu", k);
        EXPECT_NE(pvd.find(name), std::string::npos);
        EXPECT_TRUE(std::filesystem::exists(dir / "pores" / name));
        std::snprintf(name, sizeof name, "throats_%04d.vtu", k);
        EXPECT_TRUE(std::filesystem::exists(dir / "throats" / name));
    }
    std::filesystem::remove_all(dir);
}

} // namespace
} // namespace dempnm::lab
