// dempnm triaxial [case.toml] --specimen DIR [--suction S] --out DIR: drained triaxial compression
// of a prepared specimen (lab/triaxial.hpp), dry or (with the water coupling) at a suction.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/lab/process.hpp"
#include "dempnm/lab/triaxial.hpp"
#include "dempnm/lab/water_coupling.hpp"
#include "dempnm/lab/wetting.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

namespace dempnm::app {
namespace {

struct TriaxialOptions {
    CaseOptions c;
    std::string specimen;
    double suction = 0.0;
    bool has_suction = false;
};

void run_triaxial_command(const TriaxialOptions& o) {
    ParamSet params = load_case("triaxial", o.c);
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
    run.quiet = o.c.quiet;
    run.has_suction = o.has_suction;
    run.suction = o.suction;
    lab::check_triaxial(tp, run);
    if (o.c.check) {
        std::printf("triaxial: the case and the specimen are valid (--check: nothing run)\n");
        return;
    }
    run.out_dir = required_out(o.c);
    run.threads = use_threads(o.c.threads);
    stop_on_signals();
    run.case_toml = "# dempnm 0.1.0, command 'triaxial', " + std::to_string(run.threads) +
                    " thread(s), --specimen " + o.specimen + "\n" + params.to_toml();
    const io::JsonObject j = lab::run_triaxial(tp, run, water.get());
    const auto out = std::filesystem::path(o.c.out);
    io::ensure_directory(out / "plots");
    lab::run_plot("plot", "plot_triaxial.py",
                  {(out / "triaxial.csv").string(), (out / "plots").string()}, o.c.quiet);
    // Uniform, bulging or a shear band (lab/localisation.hpp): from the run's snapshots.
    lab::LocalisationParams lp;
    lp.critical_window = tp.critical_window;
    const auto loc = lab::analyse_localisation(out, lp);
    if (!o.c.quiet)
        print_localisation(loc);
    lab::run_plot("plot", "plot_localisation.py",
                  {(out / "localisation.csv").string(), (out / "plots").string()}, o.c.quiet);
    std::printf("%s\n", j.line().c_str());
}

} // namespace

void register_triaxial(CLI::App& app) {
    auto o = std::make_shared<TriaxialOptions>();
    auto* cmd = app.add_subcommand(
        "triaxial", "Drained triaxial compression of a prepared specimen (membrane or rigid "
                    "cylinder, constant strain rate); rerun on the same --out to resume");
    add_case_options(cmd, o->c, "triaxial");
    add_run_options(cmd, o->c);
    cmd->add_option("--specimen", o->specimen, "a 'dempnm prepare' run folder (required)");
    cmd->add_option("--suction", o->suction,
                    "matric suction [Pa]: the specimen is wetted at s (0: saturated, no capillary "
                    "force); without it the test is dry");
    cmd->callback([o, cmd] {
        o->has_suction = cmd->count("--suction") > 0;
        run_triaxial_command(*o);
    });
}

} // namespace dempnm::app
