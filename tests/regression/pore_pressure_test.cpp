// The pore-pressure model end to end (issue 16): a small prepared specimen, unloaded to 10 kPa and
// wetted in the rigid mould. Checked against closed forms and invariants, not earlier outputs:
// * Terzaghi at saturation: below the air entry (s = 10 kPa, S_r = 1) the skeleton's contact
//   stress is σ_net + s on every axis within 2 % of s (χ = 1), while the net boundary stress holds
//   σ_net;
// * the stress partition boundary = contact + fluid holds within 1 % on every axis, at saturation
//   and with air in the specimen;
// * bit-identical on 1 and 2 threads, and across a checkpoint and restart of the coupled run;
// * the same Terzaghi check under the flexible membrane, in the triaxial test's consolidation:
//   the membrane passes the water's pull T on to the skeleton, so χ from the contact stress is
//   T / s on the mantle and (T_top + T_bottom) / 2s on the platens, ≈ 1 at S_r = 1, with the net
//   lateral stress at σ3 and the partition boundary = contact + fluid within 2 %.
#include "dempnm/core/error.hpp"
#include "dempnm/core/parameters.hpp"
#include "dempnm/coupling/capillary.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/io/json_read.hpp"
#include "dempnm/lab/specimen.hpp"
#include "dempnm/lab/triaxial.hpp"
#include "dempnm/lab/water_coupling.hpp"
#include "dempnm/lab/wetting.hpp"

#include "small_specimens.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <omp.h>
#include <unistd.h>

namespace dempnm::lab {
namespace {

constexpr double density = test::specimen_density;
using test::same_bits;
using test::small_specimen;
using test::specimen300;

coupling::CouplingOptions pressure_options(double suction) {
    coupling::CouplingOptions co;
    co.suction = suction;
    co.model = coupling::WaterModel::pore_pressure;
    return co;
}

struct Wetted {
    dem::System system;
    WettingReport report;
    coupling::WaterFigures water_figures;
};

Wetted wet(double suction, int threads) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    Wetted w{specimen300(), {}, {}};
    WettingParams p;
    p.suction = suction;
    coupling::CapillaryCoupling water(pressure_options(suction));
    w.report = wet_specimen(p, w.system, water, {});
    w.water_figures = water.figures();
    omp_set_num_threads(saved);
    return w;
}

const Wetted& wet10() {
    static const Wetted w = wet(10e3, 1);
    return w;
}

void expect_partition(const WaterMeasures& m) {
    for (int a = 0; a < 3; ++a) {
        const double b = m.boundary_stress(a, a);
        const double sum = m.contact_stress(a, a) + m.fluid_stress(a, a);
        EXPECT_NEAR(sum, b, 0.01 * std::abs(b)) << "axis " << a;
    }
    EXPECT_LT(m.partition_error, 0.01);
}

} // namespace

TEST(PorePressure, TerzaghiAtSaturationSkeletonCarriesNetStressPlusSuction) {
    const Wetted& w = wet10();
    const WaterMeasures& m = w.report.wetted;
    const double s = 10e3, net = 10e3;
    // Below the air entry the interior stays saturated; air enters only some of the top
    // platen's wide pores (through the gaps along the platen) and one interior pore behind them.
    EXPECT_GT(m.degree_of_saturation, 0.99);
    const auto& f = w.water_figures;
    EXPECT_EQ(f.face_wet_fraction[4], 1.0) << "bottom platen";
    EXPECT_GT(f.face_wet_fraction[5], 0.85) << "top platen";
    EXPECT_GT(f.face_wet_fraction[coupling::lateral_face], 0.95) << "mantle";
    EXPECT_LT(m.specimen.unbalanced_force_ratio, 1e-3);
    // The mould holds the mean radial stress, not σ_xx and σ_yy apart: on every axis the skeleton
    // carries that axis's net boundary stress plus s.
    for (int a = 0; a < 3; ++a) {
        const double chi = (m.contact_stress(a, a) - m.boundary_stress(a, a)) / s;
        EXPECT_NEAR(chi, 1.0, 0.02) << "axis " << a << ": contact stress " << m.contact_stress(a, a)
                                    << ", boundary " << m.boundary_stress(a, a);
        EXPECT_NEAR(m.fluid_stress(a, a), -s, 0.02 * s) << "axis " << a;
    }
    EXPECT_NEAR(m.radial_boundary_stress, net, 0.01 * net);
    EXPECT_NEAR(m.boundary_stress(2, 2), net, 0.02 * net);
    EXPECT_NEAR(m.chi, 1.0, 0.02);
    EXPECT_NEAR(m.chi_check, 1.0, 0.02);
    expect_partition(m);
}

TEST(PorePressure, PartitionHoldsWithAirInTheSpecimen) {
    const Wetted w = wet(40e3, 1);
    const WaterMeasures& m = w.report.wetted;
    EXPECT_LT(m.degree_of_saturation, 1.0) << "air has entered at 40 kPa";
    EXPECT_LT(m.specimen.unbalanced_force_ratio, 1e-3);
    expect_partition(m);
    EXPECT_GT(m.chi, 0.0);
    EXPECT_LT(m.chi, 1.0);
}

TEST(PorePressure, ThreadCountDoesNotChangeBits) {
    const Wetted a = wet10();
    const Wetted b = wet(10e3, 2);
    EXPECT_TRUE(same_bits(a.system.particles.position, b.system.particles.position));
    EXPECT_TRUE(same_bits(a.system.particles.fluid_force, b.system.particles.fluid_force));
    EXPECT_EQ(a.report.wet_steps, b.report.wet_steps);
}

TEST(PorePressure, RestartWithTheFluidChannelIsBitIdentical) {
    // A coupled run at 40 kPa (air and menisci), chunk by chunk with the update policy and the
    // fluid refresh; interrupted after half of it, saved, restored into a fresh System and a fresh
    // coupling, continued: the same bits as the uninterrupted run.
    const double s = 40e3;
    const auto chunks = [&](dem::System& sys, coupling::CapillaryCoupling& water, int n) {
        for (int k = 0; k < n; ++k) {
            sys.run(200);
            (void)water.maybe_update(sys, mould_outline(sys), 0.0);
        }
    };
    dem::System a = specimen300();
    coupling::CapillaryCoupling wa(pressure_options(s));
    wa.update(a, mould_outline(a), 0.0);
    chunks(a, wa, 3);
    const auto file = std::filesystem::temp_directory_path() / "dempnm_pore_pressure_restart.ckpt";
    io::save_checkpoint(file, a, wa.save_state());
    chunks(a, wa, 3);

    dem::System b;
    std::string extra;
    io::load_checkpoint(file, b, &extra);
    std::filesystem::remove(file);
    coupling::CapillaryCoupling wb(pressure_options(s));
    wb.load_state(extra);
    wb.restore_network(b);
    chunks(b, wb, 3);
    EXPECT_FALSE(a.particles.fluid_force.empty());
    EXPECT_TRUE(same_bits(a.particles.position, b.particles.position));
    EXPECT_TRUE(same_bits(a.particles.fluid_force, b.particles.fluid_force));
    EXPECT_EQ(a.planes[1].fluid_tension, b.planes[1].fluid_tension);

    coupling::CouplingOptions other = pressure_options(s);
    other.model = coupling::WaterModel::interfacial_area;
    coupling::CapillaryCoupling wc(other);
    EXPECT_THROW(wc.load_state(extra), InputError) << "a resumed run must keep the model";
}

TEST(PorePressure, RestartWithTheWaterMemoryIsBitIdentical) {
    // The water's memory across rebuilds (coupling.water_memory): a rebuild after every chunk
    // (update_displacement tiny), so that the resumed run's next networks take their states from
    // the checkpoint's; the same bits and pore states as the uninterrupted run. A CPL3-era state
    // (without the memory) is refused naming the key.
    const double s = 40e3;
    coupling::CouplingOptions co = pressure_options(s);
    co.water_memory = true;
    co.update_displacement = 1e-4;
    const auto chunks = [&](dem::System& sys, coupling::CapillaryCoupling& water, int n) {
        for (int k = 0; k < n; ++k) {
            sys.run(200);
            (void)water.maybe_update(sys, mould_outline(sys), 0.0);
        }
    };
    dem::System a = specimen300();
    coupling::CapillaryCoupling wa(co);
    wa.update(a, mould_outline(a), 0.0);
    chunks(a, wa, 2);
    const std::string saved = wa.save_state();
    dem::System b = a;
    chunks(a, wa, 2);
    EXPECT_GE(wa.figures().network_builds, 5u);
    EXPECT_GT(wa.figures().carried_pores, wa.figures().pores / 2) << "most pores carry over";
    coupling::CapillaryCoupling wb(co);
    wb.load_state(saved);
    wb.restore_network(b);
    chunks(b, wb, 2);
    EXPECT_TRUE(same_bits(a.particles.position, b.particles.position));
    EXPECT_TRUE(same_bits(a.particles.fluid_force, b.particles.fluid_force));
    ASSERT_EQ(wa.pore_state().size(), wb.pore_state().size());
    EXPECT_TRUE(
        std::equal(wa.pore_state().begin(), wa.pore_state().end(), wb.pore_state().begin()));
    coupling::CouplingOptions off = co;
    off.water_memory = false;
    coupling::CapillaryCoupling wc(off);
    EXPECT_THROW(wc.load_state(saved), InputError) << "a resumed run must keep the memory";
}

TEST(PorePressure, MembraneTriaxialAtSaturationCarriesNetStressPlusSuction) {
    // A 500-sphere dense specimen (300 spheres do not come to rest under the membrane even dry:
    // unbalanced-force ratio 0.02-0.03 after 300,000 steps a stage; docs/coupling.md), seated
    // under the membrane at the preparation stress, unloaded to σ3 = 10 kPa, wetted at
    // s = 10 kPa (below the air entry) with the pore-pressure model and sheared by 1e-4 only.
    const double s = 10e3, sigma3 = 10e3;
    const auto dir = std::filesystem::temp_directory_path() /
                     ("dempnm_membrane_pore_pressure_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "specimen");
    // One thread: on a loaded machine two threads meeting at every step's barrier are slower
    // than one (the results are bit-identical either way).
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    io::save_checkpoint(dir / "specimen" / "specimen.checkpoint",
                        test::small_specimen(500, 11.7e-6, 34.5e-6));
    TriaxialParams p;
    p.lateral_boundary = "membrane";
    p.confining_stress = sigma3;
    p.axial_strain_target = 1e-4;
    p.critical_window = 1e-4;
    p.peak_window = 0.0;
    p.output_strain_interval = 1e-4;
    p.inertial_number = 1e-2;
    TriaxialRun run;
    run.specimen_dir = dir / "specimen";
    run.out_dir = dir / "out";
    run.quiet = true;
    run.has_suction = true;
    run.suction = s;
    coupling::CouplingOptions co = pressure_options(s);
    co.lateral_pull_on_cylinder = false; // the membrane takes it
    CapillaryWater water(co, [](const dem::System& sys) { return mould_outline(sys, true); });
    (void)run_triaxial(p, run, &water);
    omp_set_num_threads(saved);
    const io::JsonValue j = io::read_json_file(run.out_dir / "summary.json");
    std::filesystem::remove_all(dir);

    const auto at = [&](const std::string& path) { return j.number_at(path); };
    const io::JsonValue* reached = j.find("consolidation.equilibrium_reached");
    ASSERT_NE(reached, nullptr);
    EXPECT_TRUE(reached->boolean) << "unbalanced-force ratio "
                                  << at("consolidation.unbalanced_force_ratio");
    EXPECT_GT(at("consolidation.degree_of_saturation"), 0.99);
    // The water's pull on the boundary: the mantle and the bottom platen stay wetted; air enters
    // only some of the top platen's widest pores.
    const double t_lat = at("water.fluid_tension_Pa.lateral");
    const double t_top = at("water.fluid_tension_Pa.top");
    const double t_bottom = at("water.fluid_tension_Pa.bottom");
    EXPECT_GT(t_lat, 0.99 * s);
    EXPECT_LE(t_lat, s);
    EXPECT_NEAR(t_bottom, s, 1e-9 * s);
    EXPECT_GT(t_top, 0.75 * s);
    // Net boundary stresses on σ3. The membrane's is what it exerts less the water's pull, and
    // its stress control sets it every chunk from the share of its pressure that it exerts, so
    // it is σ3 up to that share's change within a chunk (1e-3: without the gain on the pull the
    // net stress would be σ3 − (1 − share) T, 1.5 % low here). The platens: the consolidation's
    // 2 % tolerance.
    EXPECT_NEAR(at("consolidation.radial_stress_Pa"), sigma3, 1e-3 * sigma3);
    EXPECT_NEAR(at("consolidation.axial_stress_Pa"), sigma3, 0.02 * sigma3);
    // χ from the contact stress. Radially against its closed form from the mantle's pull: the
    // interior is saturated, so the spheres next to the mantle feel no net pressure and the
    // skeleton carries the net stress plus the pull, χ = T / s, within the partition's 1 % of
    // σ3 = 0.01 s; and ≈ 1 (the pull 0.99-1 s). Axially the top platen's drained pores pull
    // less, but the menisci over them pull the top spheres down instead (the water body ends at
    // them), so χ_axial is the fluid's whole axial stress over s (the partition), still ≈ 1.
    const double chi = at("consolidation.chi"), chi_axial = at("consolidation.chi_axial");
    EXPECT_NEAR(chi, t_lat / s, 0.01);
    EXPECT_NEAR(chi, 1.0, 0.02);
    EXPECT_NEAR(chi_axial, -at("consolidation.capillary_axial_stress_Pa") / s, 0.02);
    // The water's axial resultant on particles and platens is balanced (a membrane cannot take
    // it): what is spread over the particles is the platens' mean pull on the rim beyond the
    // cells' footprint where the top's drained pores make the two platens differ, a few % of
    // s × the platen area at most, and χ_axial carries that much doubt: within 0.05.
    const double platen = at("consolidation.volume_m3") / at("consolidation.height_m");
    EXPECT_LT(std::abs(at("water.axial_fluid_residual_N")), 0.03 * s * platen);
    EXPECT_NEAR(chi_axial, 1.0, 0.05);
    // Boundary = contact + fluid (pressure, menisci, pull) on both directions.
    EXPECT_LT(at("consolidation.stress_partition_error"), 0.02);
    EXPECT_EQ(at("escaped_particles"), 0.0);
}

} // namespace dempnm::lab
