// dempnm run [case.toml] --out DIR: the main job. Today: a specimen prepared like the paper's (at a
// small default size), its pore network and soil-water retention curve, and the plots:
//   DIR/specimen/  packing.csv, specimen.checkpoint, summary.json, curves/, ParaView series
//   DIR/swrc/      swrc.csv, summary.json, pores.csv, throats.csv, ParaView series
//   DIR/plots/     preparation.png, swrc.png
#include "case_util.hpp"
#include "commands.hpp"
#include "process.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/dem_output.hpp"
#include "dempnm/lab/swrc.hpp"

#include <cstdio>
#include <filesystem>

namespace dempnm::app {
namespace {

// SWRC keys the run sets itself from the prepared specimen.
bool run_sets(const std::string& key) {
    return key == "packing.file" || key == "specimen.box" || key == "specimen.cylinder" ||
           key == "specimen.axis";
}

/// Copy into `to` every key of its schema that the user set in `from` under `prefix` + key,
/// except the SWRC keys the run sets itself.
void copy_user_settings(const ParamSet& from, const std::string& prefix, ParamSet& to) {
    for (const auto& spec : to.schema()) {
        const std::string key = prefix + spec.key;
        if ((!prefix.empty() && run_sets(spec.key)) || !from.is_set(key))
            continue;
        to.copy_from(from, key, spec.key, "run.toml");
    }
}

struct RunOptions {
    std::string case_path;
    std::vector<std::string> sets;
    std::int64_t particles = 0;
    bool particles_given = false; ///< the schema checks the range of --particles
    int threads = 0;
    std::string out;
    bool quiet = false;
    bool check = false;
};

void run_main(const RunOptions& o) {
    ParamSet params = load_case("run", o.case_path, o.sets);
    if (o.particles_given)
        params.set_integer("specimen.particles", o.particles, "--particles");

    // The specimen's and the SWRC's parameters, both validated before anything runs.
    ParamSet prep(case_schema("prepare"));
    copy_user_settings(params, "", prep);
    if (!params.is_set("specimen.particles"))
        prep.set_integer("specimen.particles", params.integer("specimen.particles"), "run");
    ParamSet sw(lab::swrc_schema());
    copy_user_settings(params, "swrc.", sw);
    {
        const lab::SpecimenParams sp = lab::specimen_params(prep);
        if (!sp.grading_curve.empty())
            (void)lab::read_grading_curve(sp.grading_curve);
        (void)lab::swrc_settings(sw);
    }
    if (o.check) {
        std::printf("run: the case is valid (--check: nothing run)\n");
        return;
    }
    if (o.out.empty())
        throw CLI::RequiredError("--out");
    const int threads = use_threads(o.threads);
    const std::filesystem::path dir = o.out;
    start_run_folder(dir, params, "run", threads);

    // 1. The specimen.
    io::ensure_directory(dir / "specimen");
    const PreparedSpecimen specimen = prepare_in_folder(prep, dir / "specimen", threads, o.quiet);
    if (!specimen.void_ratio_on_target && !o.quiet)
        std::fprintf(stderr, "run: warning: the specimen missed its target void ratio (see "
                             "specimen/summary.json)\n");

    // 2. Its pore network and SWRC, with the platens and the lateral surface as boundaries.
    const dem::System& s = specimen.system;
    set_swrc_specimen(sw, s, dir / "specimen" / "packing.csv");
    const lab::SwrcSettings settings = lab::swrc_settings(sw);
    const io::Packing packing = io::packing_of(s);
    io::ensure_directory(dir / "swrc");
    const lab::SwrcResult r = lab::run_swrc(packing.centres, packing.radii, settings);
    lab::write_swrc_results(r, settings, sw, dir / "swrc", packing.centres);
    if (!o.quiet)
        std::fprintf(stderr, "run: SWRC air entry %.3g kPa, residual suction %.3g kPa\n",
                     r.analysis.tangent.air_entry_suction / 1e3,
                     r.analysis.tangent.residual_suction / 1e3);

    // 3. Plots.
    io::ensure_directory(dir / "plots");
    run_plot("run", "plot_preparation.py",
             {(dir / "specimen/curves/preparation.csv").string(),
              (dir / "plots/preparation.png").string()},
             o.quiet);
    run_plot("run", "plot_swrc.py",
             {(dir / "swrc/swrc.csv").string(), "-o", (dir / "plots/swrc.png").string()}, o.quiet);
    if (!o.quiet)
        std::fprintf(stderr, "run: results in %s\n", dir.c_str());
}

} // namespace

void set_swrc_specimen(ParamSet& sw, const dem::System& s, const std::filesystem::path& packing) {
    if (!s.cylinders.empty())
        sw.set_numbers("specimen.cylinder",
                       {s.cylinders[0].cx, s.cylinders[0].cy, s.cylinders[0].radius,
                        s.planes[0].point.z(), s.planes[1].point.z()},
                       "specimen");
    else
        sw.set_numbers("specimen.box",
                       {s.planes[2].point.x(), s.planes[4].point.y(), s.planes[0].point.z(),
                        s.planes[3].point.x(), s.planes[5].point.y(), s.planes[1].point.z()},
                       "specimen");
    sw.set_text("specimen.axis", "z", "specimen");
    sw.set_text("packing.file", packing.string(), "specimen");
}

std::vector<ParamSpec> run_schema() {
    std::vector<ParamSpec> out = case_schema("prepare");
    for (auto& spec : out)
        if (spec.key == "specimen.particles")
            spec.default_number = 2000; // a demonstration size
    for (auto spec : lab::swrc_schema()) {
        if (run_sets(spec.key))
            continue;
        spec.key = "swrc." + spec.key;
        out.push_back(spec);
    }
    return out;
}

void register_run(CLI::App& app) {
    auto o = std::make_shared<RunOptions>();
    auto* cmd = app.add_subcommand(
        "run",
        "The main job: prepare a specimen, extract its pore network, compute its SWRC, plot");
    cmd->add_option("case", o->case_path, "TOML case file (see 'dempnm print-defaults run')")
        ->check(CLI::ExistingFile);
    add_set_option(cmd, o->sets);
    cmd->add_option("--particles", o->particles, "number of spheres (default 2000)");
    cmd->add_option("--threads", o->threads, "OpenMP threads (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--out", o->out, "run folder (required unless --check)");
    cmd->add_flag("--quiet", o->quiet, "no progress output");
    cmd->add_flag("--check", o->check, "validate the case and the command line, run nothing");
    cmd->callback([o, cmd] {
        o->particles_given = cmd->count("--particles") > 0;
        run_main(*o);
    });
}

} // namespace dempnm::app
