// dempnm wet [case.toml] --specimen DIR --suction S --out DIR: the suction-controlled isotropic
// state of a prepared specimen (issue 9): unload to the net stress, drain the pore network to s,
// set the capillary forces and relax; χ at the end of consolidation.
//   DIR/summary.json          suction_Pa, degree_of_saturation, chi, void_ratio, the tensors ...
//   DIR/curves/wetting.csv    one row per chunk of steps of each relaxation
//   DIR/wetted.checkpoint     the wetted specimen (with the coupling state)
//   DIR/particles.pvd, contacts.pvd, walls.pvd, pores.vtu   ParaView
// The run is built in DIR.partial and renamed to DIR when complete.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/progress.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/dem/pair_kernel.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/io/dem_output.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/lab/water_coupling.hpp"
#include "dempnm/lab/wetting.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace dempnm::app {
namespace {

struct WetOptions {
    std::string case_path, specimen, out;
    std::vector<std::string> sets;
    double suction = std::numeric_limits<double>::quiet_NaN();
    int threads = 0;
    bool quiet = false, check = false;
};

std::vector<std::vector<double>> rows(const Mat3& m) {
    return {{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}};
}

/// χ on axis a: (σ'_aa − σ_boundary,aa)/s, the share of the suction the skeleton carries beyond
/// that axis's net boundary stress (NaN at s = 0).
double chi_axis(const lab::WaterMeasures& m, int a) {
    return m.suction > 0.0 ? (m.contact_stress(a, a) - m.boundary_stress(a, a)) / m.suction
                           : std::numeric_limits<double>::quiet_NaN();
}

io::JsonObject state_json(const lab::WaterMeasures& m) {
    io::JsonObject j;
    j.add("suction_Pa", m.suction)
        .add("degree_of_saturation", m.degree_of_saturation)
        .add("mean_beta", m.mean_beta)
        .add("capillary_pairs", m.capillary_pairs)
        .add("chi", m.chi)
        .add("chi_from_capillary_stress", m.chi_check)
        .add("radial_contact_stress_Pa", m.radial_contact_stress)
        .add("radial_capillary_stress_Pa", m.radial_capillary_stress)
        .add("void_ratio", m.specimen.void_ratio)
        .add("axial_stress_Pa", m.specimen.axial_stress)
        .add("radial_stress_Pa", m.specimen.radial_stress)
        .add("coordination_number", m.specimen.coordination)
        .add("mechanical_coordination_number", m.specimen.mechanical_coordination)
        .add("unbalanced_force_ratio", m.specimen.unbalanced_force_ratio)
        .add("boundary_stress_Pa", rows(m.boundary_stress))
        .add("contact_stress_Pa", rows(m.contact_stress))
        .add("capillary_stress_Pa", rows(m.capillary_stress))
        .add("fluid_stress_Pa", rows(m.fluid_stress))
        .add("chi_axes", std::vector<double>{chi_axis(m, 0), chi_axis(m, 1), chi_axis(m, 2)})
        .add("stress_partition_error", m.partition_error);
    return j;
}

/// Pores of the coupling's last network with their phase (0 water, 1 trapped water, 2 air,
/// 3 trapped air) and volume.
void write_pores(const std::filesystem::path& path, const coupling::CapillaryCoupling& water) {
    const pnm::PoreNetwork* net = water.network();
    if (!net)
        return;
    std::vector<double> phase, volume;
    for (std::size_t p = 0; p < net->pore_count(); ++p) {
        phase.push_back(static_cast<double>(water.pore_state()[p]));
        volume.push_back(net->pore_volume[p]);
    }
    io::VtkMesh mesh = io::pore_mesh(*net, water.build_positions());
    mesh.cell_data.push_back(io::scalar_array("phase", std::move(phase)));
    mesh.cell_data.push_back(io::scalar_array("volume", std::move(volume)));
    io::write_vtu(path, mesh);
}

void run_wet(const WetOptions& o) {
    ParamSet params = load_case("wet", o.case_path, o.sets);
    if (!std::isnan(o.suction))
        params.set_number("wetting.suction", o.suction, "--suction");
    const lab::WettingParams wp = lab::wetting_params(params);
    coupling::CouplingOptions co = coupling::coupling_options(params);
    co.suction = wp.suction;
    if (o.specimen.empty())
        throw CLI::RequiredError("--specimen");
    const std::filesystem::path spec = o.specimen;
    const std::filesystem::path ckpt = spec / "specimen.checkpoint";
    if (!std::filesystem::exists(ckpt))
        throw InputError("--specimen " + o.specimen +
                         ": no specimen.checkpoint in that folder "
                         "(expected a 'dempnm prepare' run folder)");
    dem::System sys;
    io::load_checkpoint(ckpt, sys);
    (void)lab::mould_outline(sys); // a specimen with a mould and platens
    if (o.check) {
        std::printf("wet: the case and the specimen are valid (--check: nothing run)\n");
        return;
    }
    if (o.out.empty())
        throw CLI::RequiredError("--out");
    const int threads = use_threads(o.threads);
    stop_on_signals();
    const std::filesystem::path dir = o.out;
    std::filesystem::path work = dir;
    work += ".partial";
    std::filesystem::remove_all(work);
    start_run_folder(work, params, "wet", threads);

    coupling::CapillaryCoupling water(co);
    io::DemSnapshotSeries series(work);
    Progress progress("wet", o.quiet);
    std::string curve = "stage,step,suction_Pa,degree_of_saturation,mean_beta,capillary_pairs,"
                        "axial_stress_Pa,radial_stress_Pa,radial_contact_stress_Pa,"
                        "radial_capillary_stress_Pa,axial_contact_stress_Pa,"
                        "axial_capillary_stress_Pa,chi,void_ratio,coordination_number,"
                        "unbalanced_force_ratio\n";
    std::string last_stage;
    auto observer = [&](const std::string& stage, const dem::System& s, const lab::WaterMeasures& m,
                        double fraction) {
        if (stage != last_stage) {
            series.write(s, s.time);
            last_stage = stage;
        }
        char row[512];
        std::snprintf(row, sizeof row,
                      "%s,%lld,%.9g,%.9g,%.9g,%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,"
                      "%.6g\n",
                      stage.c_str(), static_cast<long long>(s.step_count), m.suction,
                      m.degree_of_saturation, m.mean_beta, m.capillary_pairs,
                      m.specimen.axial_stress, m.specimen.radial_stress, m.radial_contact_stress,
                      m.radial_capillary_stress, m.contact_stress(2, 2), m.capillary_stress(2, 2),
                      m.chi, m.specimen.void_ratio, m.specimen.coordination,
                      m.specimen.unbalanced_force_ratio);
        curve += row;
        char fig[200];
        std::snprintf(fig, sizeof fig, "Sr=%.3f sa=%.2f kPa sr=%.2f kPa chi=%.3f ufr=%.1e",
                      m.degree_of_saturation, m.specimen.axial_stress / 1e3,
                      m.specimen.radial_stress / 1e3, m.chi, m.specimen.unbalanced_force_ratio);
        progress.update(fraction, stage + " " + fig + " step " + std::to_string(s.step_count));
    };
    const lab::WettingReport rep = lab::wet_specimen(wp, sys, water, observer);
    series.write(sys, sys.time);
    io::ensure_directory(work / "curves");
    io::write_text_file(work / "curves" / "wetting.csv", curve);
    io::save_checkpoint(work / "wetted.checkpoint", sys, water.save_state());
    write_pores(work / "pores.vtu", water);

    const auto& m = rep.wetted;
    io::JsonObject opts;
    opts.add("model", coupling::to_string(co.model))
        .add("trapped_pressure", coupling::to_string(co.trapped_pressure))
        .add("beta_rule", coupling::to_string(co.rule))
        .add("throat_radius", coupling::to_string(co.radius))
        .add("gap_fraction", co.gap_fraction)
        .add("trapping", co.trapping)
        .add("pendular_bridges", co.pendular_bridges)
        .add("entry_pressure",
             co.network.entry_pressure == pnm::EntryPressureMethod::msp ? "msp" : "inscribed");
    io::JsonObject j = state_json(m);
    j.add("net_stress_Pa", wp.net_stress)
        .add("specimen", std::filesystem::absolute(spec).lexically_normal().string())
        .add("coupling", opts)
        .add("network", lab::network_json(water.figures()))
        .add("pendular_bridges", lab::bridges_json(water))
        .add("wet_fraction_bottom_top_lateral",
             std::vector<double>{water.figures().face_wet_fraction[4],
                                 water.figures().face_wet_fraction[5],
                                 water.figures().face_wet_fraction[coupling::lateral_face]})
        .add("water_air_facets", water.figures().water_air_facets)
        .add("unloaded", state_json(rep.unloaded))
        .add("unload_steps", rep.unload_steps)
        .add("wet_steps", rep.wet_steps)
        .add("threads", threads)
        .add("pair_kernel", dem::pair_kernel_name(dem::active_pair_kernel()))
        .add("wall_seconds", rep.seconds);
    io::write_text_file(work / "summary.json", j.pretty() + "\n");
    // Complete: replace the run folder by the finished one.
    std::filesystem::remove_all(dir);
    std::filesystem::rename(work, dir);
    char line[200];
    std::snprintf(line, sizeof line, "s=%.0f Pa Sr=%.3f chi=%.3f e=%.4f, %.0f s", m.suction,
                  m.degree_of_saturation, m.chi, m.specimen.void_ratio, rep.seconds);
    progress.finish(line);
    std::printf("%s\n", io::JsonObject()
                            .add("suction_Pa", m.suction)
                            .add("degree_of_saturation", m.degree_of_saturation)
                            .add("model", coupling::to_string(co.model))
                            .add("chi", m.chi)
                            .add("void_ratio", m.specimen.void_ratio)
                            .add("wall_seconds", rep.seconds)
                            .line()
                            .c_str());
}

} // namespace

void register_wet(CLI::App& app) {
    auto o = std::make_shared<WetOptions>();
    auto* cmd = app.add_subcommand(
        "wet", "Suction-controlled isotropic state of a prepared specimen: unload to the net "
               "stress, drain to the suction, capillary forces, equilibrium, chi");
    cmd->add_option("case", o->case_path, "TOML case file (see 'dempnm print-defaults wet')")
        ->check(CLI::ExistingFile);
    cmd->add_option("--specimen", o->specimen, "a 'dempnm prepare' run folder");
    cmd->add_option("--suction", o->suction, "suction s = u_a - u_w [Pa] (overrides the case)");
    cmd->add_option("--threads", o->threads, "OpenMP threads (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--out", o->out, "run folder (required unless --check)");
    add_set_option(cmd, o->sets);
    cmd->add_flag("--quiet", o->quiet, "no progress line");
    cmd->add_flag("--check", o->check, "validate the case, the specimen and the command line");
    cmd->callback([o] { run_wet(*o); });
}

} // namespace dempnm::app
