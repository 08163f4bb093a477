// dempnm triaxial [case.toml] --specimen DIR [--suction S] --out DIR: drained triaxial compression
// of a prepared specimen (lab/triaxial.hpp), dry or (with the water coupling) at a suction.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/lab/triaxial.hpp"
#include "dempnm/lab/water_coupling.hpp"
#include "dempnm/lab/wetting.hpp"
#include "plot_util.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

namespace dempnm::app {
namespace {

struct TriaxialOptions {
    std::string case_path, specimen, out;
    std::vector<std::string> sets;
    double suction = 0.0;
    bool has_suction = false;
    int threads = 0;
    bool quiet = false, check = false;
};

void run_triaxial_command(const TriaxialOptions& o) {
    ParamSet params = load_case("triaxial", o.case_path, o.sets);
    lab::apply_triaxial_preset(params); // run.toml records the preset's values
    const lab::TriaxialParams tp = lab::triaxial_params(params);
    if (o.specimen.empty())
        throw CLI::RequiredError("--specimen");
    std::unique_ptr<lab::CapillaryWater> water;
    if (o.has_suction) {
        if (!(std::isfinite(o.suction) && o.suction >= 0.0))
            throw InputError("--suction " + std::to_string(o.suction) +
                             ": expected a finite suction >= 0 Pa");
        coupling::CouplingOptions co = coupling::coupling_options(params);
        co.suction = o.suction;
        const bool membrane = tp.lateral_boundary == "membrane";
        co.lateral_pull_on_cylinder = !membrane; // else the membrane takes the pull (pore pressure)
        water = std::make_unique<lab::CapillaryWater>(
            co, [membrane](const dem::System& s) { return lab::mould_outline(s, membrane); });
    }
    lab::TriaxialRun run;
    run.specimen_dir = o.specimen;
    run.quiet = o.quiet;
    run.has_suction = o.has_suction;
    run.suction = o.suction;
    lab::check_triaxial(tp, run);
    if (o.check) {
        std::printf("triaxial: the case and the specimen are valid (--check: nothing run)\n");
        return;
    }
    if (o.out.empty())
        throw CLI::RequiredError("--out");
    run.out_dir = o.out;
    run.threads = use_threads(o.threads);
    stop_on_signals();
    run.case_toml = "# dempnm 0.1.0, command 'triaxial', " + std::to_string(run.threads) +
                    " thread(s), --specimen " + o.specimen + "\n" + params.to_toml();
    const io::JsonObject j = lab::run_triaxial(tp, run, water.get());
    const auto out = std::filesystem::path(o.out);
    io::ensure_directory(out / "plots");
    run_plot_script("plot_triaxial.py", {(out / "triaxial.csv").string(), (out / "plots").string()},
                    o.quiet);
    // Uniform, bulging or a shear band (lab/localisation.hpp): from the run's snapshots.
    lab::LocalisationParams lp;
    lp.critical_window = tp.critical_window;
    const auto loc = lab::analyse_localisation(out, lp);
    if (!o.quiet)
        print_localisation(loc);
    run_plot_script("plot_localisation.py",
                    {(out / "localisation.csv").string(), (out / "plots").string()}, o.quiet);
    std::printf("%s\n", j.line().c_str());
}

} // namespace

void register_triaxial(CLI::App& app) {
    auto o = std::make_shared<TriaxialOptions>();
    auto* cmd = app.add_subcommand(
        "triaxial", "Drained triaxial compression of a prepared specimen (membrane or rigid "
                    "cylinder, constant strain rate); rerun on the same --out to resume");
    cmd->add_option("case", o->case_path, "TOML case file (see 'dempnm print-defaults triaxial')")
        ->check(CLI::ExistingFile);
    add_set_option(cmd, o->sets);
    cmd->add_option("--specimen", o->specimen, "a 'dempnm prepare' run folder (required)");
    cmd->add_option("--suction", o->suction,
                    "matric suction [Pa]: the specimen is wetted at s (0: saturated, no capillary "
                    "force); without it the test is dry");
    cmd->add_option("--out", o->out, "run folder (required unless --check)");
    cmd->add_option("--threads", o->threads, "OpenMP threads (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--quiet", o->quiet, "no progress line");
    cmd->add_flag("--check", o->check, "validate the case and the specimen, run nothing");
    cmd->callback([o, cmd] {
        o->has_suction = cmd->count("--suction") > 0;
        run_triaxial_command(*o);
    });
}

} // namespace dempnm::app
