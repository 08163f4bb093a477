// The oedometer (K0 compression) test end to end (lab/oedometer.hpp, issue 19) on the 300-sphere
// dense specimen (prepared isotropically at 80 kPa), dry, seated at 10 kPa and loaded in its
// rigid mould to 4 MPa (50 times the preparation stress: normally consolidated), then unloaded to
// 1 MPa. Checked against literature and invariants, not against earlier outputs:
// * K0 at the loading end against Jaky's K0 = 1 − sin φ′ with this material's φ′ = 20.6–25.0°
//   (the dempnm triaxial tests of docs/triaxial-references.md: 0.577–0.648), widened by 0.08 on
//   each side for a 300-sphere specimen (row-to-row noise about 0.01) and for Jaky being an
//   empirical fit (DEM studies of frictional spheres report 0.5–0.65 in loading);
// * K0 is measured, not set: it starts at the isotropic 1 and falls in the loading; in the
//   unloading it rises above the normally consolidated value (over-consolidation);
// * the mould is held: no lateral strain in any row;
// * at rest at the loading end, σ_h from the mould's forces equals the contacts' Love–Weber radial
//   stress (1 %), the platens carry the same stress (2 %) and the walls' forces balance
//   (|F_top + F_bottom + F_mould| below 2 % of |F_top|).
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/lab/oedometer.hpp"

#include "small_specimens.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace dempnm::lab {

TEST(Oedometer, DryK0AgainstJakyAndTheBoundaryInvariants) {
    const auto dir = std::filesystem::temp_directory_path() / "dempnm_oedometer_test";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "specimen");
    io::save_checkpoint(dir / "specimen" / "specimen.checkpoint", test::specimen300());
    OedometerParams p;
    p.vertical_stress_target = 4e6;
    p.unload_stress = 1e6;
    p.unbalanced_force_ratio = 2e-3;
    OedometerRun run;
    run.specimen_dir = dir / "specimen";
    run.out_dir = dir / "out";
    run.quiet = true;
    (void)run_oedometer(p, run, nullptr);
    // The figures from the written curve (what a user reads).
    std::vector<OedometerRow> rows;
    {
        std::ifstream in(run.out_dir / "oedometer.csv");
        std::string line;
        std::getline(in, line);
        EXPECT_EQ(line + "\n", oedometer_csv_header());
        while (std::getline(in, line)) {
            OedometerRow r;
            std::istringstream ss(line);
            std::string cell;
            std::getline(ss, cell, ',');
            r.step = std::stoll(cell);
            for (const auto& c : oedometer_columns()) {
                std::getline(ss, cell, ',');
                r.*c.field = std::stod(cell);
            }
            rows.push_back(r);
        }
    }
    ASSERT_GT(rows.size(), 20u);
    const OedometerFigures f = oedometer_figures(rows, p.k0_window, 80e3);
    const double jaky_lo = 1.0 - std::sin(25.0 * pi / 180.0);
    const double jaky_hi = 1.0 - std::sin(20.6 * pi / 180.0);
    std::printf("dry K0 %.4f over %d rows (Jaky %.3f-%.3f), C_c %.3g, M %.3g Pa\n", f.k0, f.k0_rows,
                jaky_lo, jaky_hi, f.compression_index, f.constrained_modulus);
    EXPECT_GT(f.k0, jaky_lo - 0.08)
        << "K0 " << f.k0 << " against Jaky " << jaky_lo << "-" << jaky_hi;
    EXPECT_LT(f.k0, jaky_hi + 0.08)
        << "K0 " << f.k0 << " against Jaky " << jaky_lo << "-" << jaky_hi;
    EXPECT_GT(f.k0_rows, 3);
    EXPECT_NEAR(rows.front().k0, 1.0, 0.03) << "seated isotropically";
    const OedometerRow* end = nullptr;
    for (const auto& r : rows) {
        EXPECT_EQ(r.lateral_strain, 0.0) << "the mould moved, step " << r.step;
        if (r.branch == 1.0)
            end = &r;
    }
    ASSERT_NE(end, nullptr);
    EXPECT_GE(end->vertical_stress, 0.9 * p.vertical_stress_target);
    EXPECT_LT(end->unbalanced_force_ratio, p.unbalanced_force_ratio);
    EXPECT_NEAR(end->horizontal_stress / end->contact_horizontal_stress, 1.0, 0.01);
    EXPECT_NEAR(end->top_stress / end->bottom_stress, 1.0, 0.02);
    EXPECT_LT(end->force_balance_error, 0.02);
    EXPECT_NEAR(end->k0, f.k0, 0.05);
    EXPECT_GT(rows.back().branch, 1.5) << "the unloading ran";
    EXPECT_LE(rows.back().vertical_stress, p.unload_stress);
    EXPECT_GT(rows.back().k0, end->k0 + 0.1) << "over-consolidated K0 above the normal one";
    EXPECT_GT(f.compression_index, 0.0);
    EXPECT_GT(f.constrained_modulus, 0.0);
    std::filesystem::remove_all(dir);
}

} // namespace dempnm::lab
