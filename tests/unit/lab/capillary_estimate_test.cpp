// The sensitivity's bookkeeping (issue 11): the variants change one choice each, the figures of
// a curve find its first and its largest maximum, the suction grid merges the tests' suctions,
// and the stored curves read back as written (a malformed file is a clear error).
#include "dempnm/core/error.hpp"
#include "dempnm/lab/study.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

namespace dempnm::lab {
namespace {

int differences(const coupling::CouplingOptions& a, const coupling::CouplingOptions& b) {
    return (a.rule != b.rule) + (a.radius != b.radius) + (a.trapping != b.trapping) +
           (a.network.entry_pressure != b.network.entry_pressure) +
           (a.gap_fraction != b.gap_fraction) + (a.suction != b.suction);
}

std::vector<CapillaryPoint> curve(const std::vector<double>& s, const std::vector<double>& sigma) {
    std::vector<CapillaryPoint> c;
    for (std::size_t i = 0; i < s.size(); ++i)
        c.push_back({s[i], 1.0 - 0.01 * static_cast<double>(i), 1.0, sigma[i], sigma[i],
                     s[i] > 0 ? sigma[i] / s[i] : std::nan("")});
    return c;
}

} // namespace

TEST(CapillaryEstimate, EachVariantChangesOneChoiceOfTheCase) {
    coupling::CouplingOptions base;
    const auto v = coupling_variants(base);
    ASSERT_EQ(v.size(), 10u)
        << "case + entry pressure + trapping + the other model + gap + 3 beta rules + 2 radii";
    EXPECT_EQ(v.front().name, "case");
    EXPECT_EQ(differences(v.front().options, base), 0);
    // The other water-force model (its bridges with it): the same network choices.
    EXPECT_EQ(v[3].name, "model pore_pressure");
    EXPECT_EQ(v[3].options.model, coupling::WaterModel::pore_pressure);
    EXPECT_TRUE(v[3].options.pendular_bridges);
    EXPECT_EQ(differences(v[3].options, base), 0);
    std::set<std::string> names;
    for (std::size_t k = 1; k < v.size(); ++k) {
        if (k != 3) {
            EXPECT_EQ(differences(v[k].options, base), 1) << v[k].name;
        }
        EXPECT_EQ(v[k].options.model, k == 3 ? coupling::WaterModel::pore_pressure
                                             : coupling::WaterModel::interfacial_area)
            << v[k].name;
        EXPECT_EQ(v[k].name.find(','), std::string::npos);
        EXPECT_EQ(v[k].description.find(','), std::string::npos);
        names.insert(v[k].name);
    }
    EXPECT_EQ(names.size(), v.size() - 1) << "distinct names";
    base.trapping = false;
    base.rule = dem::BetaRule::edge;
    base.gap_fraction = 0.2;
    const auto w = coupling_variants(base);
    EXPECT_EQ(w[2].name, "trapping on");
    EXPECT_EQ(w[3].options.gap_fraction, 0.0) << "the pore pressure takes no gap reach";
    EXPECT_EQ(w[4].name, "gap fraction 0");
    EXPECT_EQ(w[4].options.gap_fraction, 0.0);
    for (const auto& x : w)
        EXPECT_NE(x.name, "beta rule edge") << "the case's own rule is not a variant";
    // A pore-pressure case: the choices that change its forces, and the paper's model.
    coupling::CouplingOptions pp;
    pp.model = coupling::WaterModel::pore_pressure;
    const auto q = coupling_variants(pp);
    ASSERT_EQ(q.size(), 4u) << "case + entry pressure + trapping + the other model";
    EXPECT_EQ(q[3].name, "model interfacial_area");
    EXPECT_EQ(q[3].options.model, coupling::WaterModel::interfacial_area);
}

TEST(CapillaryEstimate, CurveFiguresFindTheFirstAndTheLargestMaximum) {
    // Rises to 7 at 20, drops at the air entry, rises again past it to 11 at 100.
    const auto c = curve({0, 10, 20, 30, 60, 100}, {0, 4, 7, 3, 6, 11});
    const CapillaryCurveFigures f = capillary_curve_figures(c);
    EXPECT_EQ(f.suction_of_first_max, 20);
    EXPECT_EQ(f.first_max_radial_stress, 7);
    EXPECT_DOUBLE_EQ(f.saturation_at_first_max, 0.98);
    EXPECT_EQ(f.suction_of_max, 100);
    EXPECT_EQ(f.max_radial_stress, 11);
    EXPECT_EQ(f.suction_near_saturation, 10);
    EXPECT_DOUBLE_EQ(f.chi_near_saturation, 0.4);
    EXPECT_EQ(f.radial_stress_at_last, 11);
    // Never falling: the first maximum is the last point.
    const auto g = capillary_curve_figures(curve({0, 10, 20}, {0, 1, 2}));
    EXPECT_EQ(g.suction_of_first_max, 20);
    EXPECT_THROW(capillary_curve_figures({}), InputError);
}

TEST(CapillaryEstimate, SuctionGridMergesTheTestsSuctions) {
    const auto s = estimate_suctions(100e3, 5, {0, 10e3, 25e3, 60e3});
    const std::vector<double> want{0, 10e3, 25e3, 50e3, 60e3, 75e3, 100e3};
    EXPECT_EQ(s, want);
    EXPECT_EQ(estimate_suctions(100e3, 0, {30e3, 10e3}), (std::vector<double>{10e3, 30e3}));
}

TEST(CapillaryEstimate, StoredCurvesReadBackAndBadFilesAreClearErrors) {
    const auto dir = std::filesystem::temp_directory_path() / "dempnm_sensitivity_test";
    std::filesystem::remove_all(dir);
    EXPECT_TRUE(read_sensitivity(dir).empty()) << "not computed";
    std::vector<SensitivityCurve> in(2);
    in[0].name = "case";
    in[0].description = "the case; all defaults";
    in[0].points = curve({0, 10e3, 20e3}, {0, 4e3, 3e3});
    in[1].name = "trapping off";
    in[1].description = "no trapping";
    in[1].points = curve({0, 10e3, 20e3}, {0, 4e3, 1e3});
    write_sensitivity(dir, in);
    const auto out = read_sensitivity(dir);
    ASSERT_EQ(out.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(out[k].name, in[k].name);
        EXPECT_EQ(out[k].description, in[k].description);
        ASSERT_EQ(out[k].points.size(), 3u);
        EXPECT_TRUE(std::isnan(out[k].points[0].chi)) << "chi at s = 0 does not exist";
        EXPECT_EQ(out[k].points[2].radial_stress, in[k].points[2].radial_stress);
        EXPECT_EQ(out[k].figures.suction_of_first_max, 10e3);
    }
    in[1].description = "a, comma";
    EXPECT_THROW(write_sensitivity(dir, in), InputError);
    {
        std::ofstream f(dir / "sensitivity/curves.csv", std::ios::app);
        f << "case,x,1,2,three,4,5,6\n";
    }
    try {
        (void)read_sensitivity(dir);
        FAIL() << "a malformed row was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("curves.csv:8: 'three' is not a number"),
                  std::string::npos)
            << e.what();
    }
    std::filesystem::remove_all(dir);
}

} // namespace dempnm::lab
