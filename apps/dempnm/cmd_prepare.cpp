// dempnm prepare [case.toml] [--particles N] [--seed S] --out DIR: the specimen of the paper
// (gravity settling in a cylindrical mould, isotropic compression to 80 kPa at e = 0.66).
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/progress.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/dem/pair_kernel.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/io/dem_output.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/lab/specimen.hpp"

#include <cmath>
#include <cstdio>

namespace dempnm::app {
namespace {

struct PrepareOptions {
    std::string case_path;
    std::vector<std::string> sets;
    std::int64_t particles = 0;
    bool particles_given = false; ///< the schema checks the range of --particles
    std::int64_t seed = -1;
    int threads = 0;
    std::string out;
    bool quiet = false;
    bool check = false;
};

char buf[256];
const char* fmt(const char* f, double a, double b, double c, double d, double e) {
    std::snprintf(buf, sizeof buf, f, a, b, c, d, e);
    return buf;
}

} // namespace

PreparedSpecimen prepare_in_folder(const ParamSet& params, const std::filesystem::path& dir,
                                   int threads, bool quiet) {
    PreparedSpecimen out;
    const bool o_quiet = quiet;

    const lab::SpecimenParams sp = lab::specimen_params(params);
    dem::System& sys = out.system;
    dem::apply_dem_parameters(params, sys);
    sys.contact.friction = sp.final_friction;
    io::DemSnapshotSeries series(dir);
    Progress progress("prepare", o_quiet);
    // The preparation curve: one row per chunk of steps.
    std::string curve = "step,time_s,stage,axial_stress_Pa,radial_stress_Pa,void_ratio,friction,"
                        "unbalanced_force_ratio,coordination_number\n";
    std::int64_t last_snapshot = -1;
    std::string last_stage;
    auto observer = [&](const std::string& stage, const dem::System& s,
                        const lab::SpecimenMeasures& m, double fraction) {
        const bool new_stage = stage != last_stage;
        if (new_stage || (sp.snapshot_interval > 0 &&
                          s.step_count - last_snapshot >= sp.snapshot_interval)) {
            series.write(s, s.time);
            last_snapshot = s.step_count;
            last_stage = stage;
        }
        char row[256];
        std::snprintf(row, sizeof row, "%lld,%.9g,%s,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n",
                      static_cast<long long>(s.step_count), s.time, stage.c_str(), m.axial_stress,
                      m.radial_stress, m.void_ratio, s.contact.friction, m.unbalanced_force_ratio,
                      m.coordination);
        curve += row;
        progress.update(fraction, stage + " " +
                                      fmt("sa=%.1f kPa sr=%.1f kPa e=%.4f mu=%.3f ufr=%.1e",
                                          m.axial_stress / 1e3, m.radial_stress / 1e3,
                                          m.void_ratio, s.contact.friction,
                                          m.unbalanced_force_ratio) +
                                      " step " + std::to_string(s.step_count));
    };
    const lab::PreparationReport rep =
        lab::prepare_specimen(sp, sys, dem::particle_density(params), observer);
    series.write(sys, sys.time);
    io::write_packing_csv(dir / "packing.csv", io::packing_of(sys));
    io::save_checkpoint(dir / "specimen.checkpoint", sys);
    io::ensure_directory(dir / "curves");
    io::write_text_file(dir / "curves" / "preparation.csv", curve);

    const auto& m = rep.final;
    const bool e_ok = sp.target_void_ratio <= 0.0 ||
                      std::abs(m.void_ratio - sp.target_void_ratio) <= sp.void_ratio_tolerance;
    io::JsonObject grading;
    if (sp.grading_curve.empty())
        grading.add("distribution", sp.grading)
            .add("distribution_note",
                 sp.grading == "uniform_by_number"
                     ? "diameters uniform by number on [d_min, d_max]: the paper gives only the "
                       "range (Liu et al. 2020), and equal likelihood of every diameter is the "
                       "reading that adds nothing to it; by mass, percent passing = "
                       "(d^4 - d_min^4)/(d_max^4 - d_min^4)"
                     : "chosen in the case (specimen.grading)")
            .add("d_min_target_m", sp.d_min)
            .add("d_max_target_m", sp.d_max);
    else
        grading.add("distribution", "curve_by_mass").add("curve_file", sp.grading_curve);
    grading.add("d10_m", rep.grading.d10)
        .add("d30_m", rep.grading.d30)
        .add("d50_m", rep.grading.d50)
        .add("d60_m", rep.grading.d60)
        .add("d_min_m", rep.grading.d_min)
        .add("d_max_m", rep.grading.d_max)
        .add("uniformity_coefficient", rep.grading.uniformity)
        .add("curvature_coefficient", rep.grading.curvature);
    std::vector<double> ladder_mu, ladder_e;
    for (const auto& [mu, e] : rep.friction_ladder) {
        ladder_mu.push_back(mu);
        ladder_e.push_back(e);
    }
    const lab::Homogeneity& h = rep.homogeneity;
    io::JsonObject homogeneity;
    homogeneity.add("boundary_layer_m", h.boundary_layer)
        .add("core_void_ratio", h.core_void_ratio)
        .add("slab_bottom_m", h.slab_bottom)
        .add("slab_top_m", h.slab_top)
        .add("slab_void_ratio", h.slab_void_ratio)
        .add("slab_spheres", h.slab_spheres)
        .add("max_slab_deviation", h.max_slab_deviation)
        .add("ring_inner_m", h.ring_inner)
        .add("ring_outer_m", h.ring_outer)
        .add("ring_void_ratio", h.ring_void_ratio)
        .add("ring_spheres", h.ring_spheres)
        .add("max_ring_deviation", h.max_ring_deviation)
        .add("fabric_xx", h.fabric(0, 0))
        .add("fabric_yy", h.fabric(1, 1))
        .add("fabric_zz", h.fabric(2, 2))
        .add("fabric_contacts", h.fabric_contacts)
        .add("fabric_anisotropy", h.fabric_anisotropy)
        .add("fabric_anisotropy_isotropic_noise", h.fabric_noise)
        .add("fabric_vertical_excess", h.fabric_vertical_excess);
    const lab::SpecimenMeasures& b = rep.before_restore;
    io::JsonObject restore;
    restore.add("steps", rep.restore_steps)
        .add("void_ratio_before", b.void_ratio)
        .add("void_ratio_after", m.void_ratio)
        .add("coordination_before", b.coordination)
        .add("coordination_after", m.coordination)
        .add("mechanical_coordination_before", b.mechanical_coordination)
        .add("mechanical_coordination_after", m.mechanical_coordination);
    io::JsonObject j;
    j.add("particles", sys.particles.size())
        .add("mould", sp.mould)
        .add("void_ratio", m.void_ratio)
        .add("porosity", m.porosity)
        .add("axial_stress_Pa", m.axial_stress)
        .add("radial_stress_Pa", m.radial_stress)
        .add("target_stress_Pa", sp.target_stress)
        .add("target_void_ratio", sp.target_void_ratio)
        .add("void_ratio_on_target", e_ok)
        .add("height_m", m.height)
        .add("radius_m", m.radius)
        .add("coordination_number", m.coordination)
        .add("mechanical_coordination_number", m.mechanical_coordination)
        .add("unbalanced_force_ratio", m.unbalanced_force_ratio)
        .add("grading", grading)
        .add("settling_gravity_m_s2", rep.gravity)
        .add("settled_void_ratio", rep.settled_void_ratio)
        .add("settling_gravity_stress_ratio", sp.gravity_stress_ratio)
        .add("settled_bottom_load_ratio", rep.settled_bottom_load_ratio)
        .add("settled_unbalanced_force_ratio", rep.settled_unbalanced_force_ratio)
        .add("settle_fall_time_s", rep.settle_fall_time)
        .add("loosest_void_ratio", rep.loosest_void_ratio)
        .add("compression_friction", rep.compression_friction)
        .add("friction_ladder_mu", ladder_mu)
        .add("friction_ladder_void_ratio", ladder_e)
        .add("stiffness_restore", restore)
        .add("homogeneity", homogeneity)
        .add("final_friction", sys.contact.friction)
        .add("seed", params.integer("specimen.seed"))
        .add("threads", threads)
        .add("pair_kernel", dem::pair_kernel_name(dem::active_pair_kernel()))
        .add("steps", rep.steps)
        .add("settle_steps", rep.settle_steps)
        .add("compression_steps", rep.compression_steps)
        .add("relax_steps", rep.relax_steps)
        .add("timestep_s", sys.dt)
        .add("wall_seconds", rep.seconds);
    io::write_text_file(dir / "summary.json", j.pretty() + "\n");
    progress.finish(fmt("e=%.4f sa=%.1f kPa sr=%.1f kPa ufr=%.1e, %.0f s", m.void_ratio,
                        m.axial_stress / 1e3, m.radial_stress / 1e3, m.unbalanced_force_ratio,
                        rep.seconds));
    out.report = rep;
    out.void_ratio_on_target = e_ok;
    return out;
}

namespace {

void run_prepare(const PrepareOptions& o) {
    ParamSet params = load_case("prepare", o.case_path, o.sets);
    if (o.particles_given)
        params.set_integer("specimen.particles", o.particles, "--particles");
    if (o.seed >= 0) params.set_integer("specimen.seed", o.seed, "--seed");
    { // the whole case is validated before the run folder is created
        const lab::SpecimenParams sp = lab::specimen_params(params);
        if (!sp.grading_curve.empty())
            (void)lab::read_grading_curve(sp.grading_curve);
    }
    if (o.check) {
        std::printf("prepare: the case is valid (--check: nothing run)\n");
        return;
    }
    if (o.out.empty())
        throw CLI::RequiredError("--out");
    const int threads = use_threads(o.threads);
    stop_on_signals();
    const std::filesystem::path dir = o.out;
    start_run_folder(dir, params, "prepare", threads);
    const PreparedSpecimen p = prepare_in_folder(params, dir, threads, o.quiet);
    const auto& m = p.report.final;
    const lab::SpecimenParams sp = lab::specimen_params(params);
    std::printf("{\"particles\":%zu,\"void_ratio\":%.6g,\"axial_stress_Pa\":%.6g,"
                "\"radial_stress_Pa\":%.6g,\"unbalanced_force_ratio\":%.3g,\"wall_seconds\":%.1f}\n",
                p.system.particles.size(), m.void_ratio, m.axial_stress, m.radial_stress,
                m.unbalanced_force_ratio, p.report.seconds);
    if (!p.void_ratio_on_target)
        throw NumericalError("the void ratio " + std::to_string(m.void_ratio) +
                             " missed the target " + std::to_string(sp.target_void_ratio) +
                             " by more than the tolerance; the specimen was written anyway");
}

} // namespace

void register_prepare(CLI::App& app) {
    auto o = std::make_shared<PrepareOptions>();
    auto* cmd = app.add_subcommand(
        "prepare", "Prepare a specimen: settle in a mould, compress isotropically to the target "
                   "stress and void ratio");
    cmd->add_option("case", o->case_path, "TOML case file (see 'dempnm print-defaults prepare')")
        ->check(CLI::ExistingFile);
    add_set_option(cmd, o->sets);
    cmd->add_option("--particles", o->particles, "number of spheres (overrides the case)");
    cmd->add_option("--seed", o->seed, "random seed (overrides the case)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--threads", o->threads, "OpenMP threads (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--out", o->out, "run folder (required unless --check)");
    cmd->add_flag("--quiet", o->quiet, "no progress line");
    cmd->add_flag("--check", o->check, "validate the case and the command line, run nothing");
    cmd->callback([o, cmd] {
        o->particles_given = cmd->count("--particles") > 0;
        run_prepare(*o);
    });
}

} // namespace dempnm::app
