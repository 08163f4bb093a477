// The oedometer's figures (lab::oedometer_figures) on synthetic curves whose answers are known in
// closed form: e = e0 − C_c log10 σ_v beyond the virgin stress (and e0' − C_s log10 σ_v in the
// unloading) gives C_c and C_s; σ_v = M ε_a gives M; K0 is the mean over the window's rows only.
// Also the CSV: one column list gives the header and the rows.
#include "dempnm/lab/oedometer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace dempnm::lab;

TEST(OedometerFigures, ClosedFormCurve) {
    const double cc = 0.12, cs = 0.02, m = 50e6, virgin = 100e3;
    std::vector<OedometerRow> rows;
    for (int k = 1; k <= 100; ++k) { // loading: ε 0.0005 ... 0.05, σ = M ε (5 ... 2500 kPa)
        OedometerRow r;
        r.axial_strain = 0.0005 * k;
        r.vertical_stress = m * r.axial_strain;
        r.void_ratio = 0.8 - cc * std::log10(std::max(r.vertical_stress, virgin) / virgin);
        r.k0 = r.axial_strain >= 0.04 - 1e-12 ? (k % 2 == 0 ? 0.55 : 0.45) : 1.0;
        rows.push_back(r);
    }
    const double e_end = rows.back().void_ratio, s_end = rows.back().vertical_stress;
    for (int k = 1; k <= 10; ++k) { // unloading to a tenth of the stress
        OedometerRow r;
        r.branch = 2.0;
        r.vertical_stress = s_end * std::pow(10.0, -0.1 * k);
        r.void_ratio = e_end + cs * std::log10(s_end / r.vertical_stress);
        r.k0 = 2.0;
        rows.push_back(r);
    }
    const OedometerFigures f = oedometer_figures(rows, 0.2, virgin);
    EXPECT_EQ(f.k0_rows, 21);                    // ε from 0.04 to 0.05
    EXPECT_NEAR(f.k0, 0.5 + 0.05 / 21.0, 1e-12); // 11 rows at 0.55, 10 at 0.45
    EXPECT_NEAR(f.constrained_modulus, m, 1e-6 * m);
    EXPECT_EQ(f.virgin_rows, 96); // σ above 100 kPa: ε > 0.002
    EXPECT_NEAR(f.compression_index, cc, 1e-9);
    EXPECT_NEAR(f.swelling_index, cs, 1e-9);
}

TEST(OedometerFigures, NoVirginRangeGivesNaN) {
    std::vector<OedometerRow> rows(5);
    for (int k = 0; k < 5; ++k) {
        rows[k].axial_strain = 1e-4 * k;
        rows[k].vertical_stress = 10e3 * (k + 1);
    }
    const OedometerFigures f = oedometer_figures(rows, 0.5, 1e6);
    EXPECT_TRUE(std::isnan(f.compression_index));
    EXPECT_TRUE(std::isnan(f.swelling_index));
}

TEST(OedometerCsv, HeaderAndRowFromOneColumnList) {
    const std::string h = oedometer_csv_header();
    EXPECT_EQ(h.rfind("step,branch,axial_strain,vertical_stress_Pa,", 0), 0u) << h;
    EXPECT_NE(h.find(",horizontal_stress_Pa,k0,void_ratio,"), std::string::npos) << h;
    OedometerRow r;
    r.step = 1234567890123;
    r.k0 = 0.5;
    const std::string line = oedometer_csv_row(r);
    EXPECT_EQ(line.rfind("1234567890123,0,0,", 0), 0u) << line;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), std::count(h.begin(), h.end(), ','));
}
