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

void run_triaxial_command(const SpecimenTestOptions& o) {
    ParamSet params = load_case("triaxial", o.c);
    lab::apply_triaxial_preset(params); // run.toml records the preset's values
    const lab::TriaxialParams tp = lab::triaxial_params(params);
    lab::SpecimenTestRun run = specimen_test_run(o);
    if (!run.shared_consolidation.empty())
        run.dry_key = lab::dry_consolidation_key(params, run.specimen_dir);
    const auto water = specimen_test_water(params, o, tp.lateral_boundary == "membrane");
    lab::check_triaxial(tp, run);
    if (o.c.check) {
        std::printf("triaxial: the case and the specimen are valid (--check: nothing run)\n");
        return;
    }
    start_specimen_test(o, params, "triaxial", run);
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
    auto* cmd = app.add_subcommand(
        "triaxial", "Drained triaxial compression of a prepared specimen (membrane or rigid "
                    "cylinder, constant strain rate); rerun on the same --out to resume");
    add_specimen_test_options(cmd, "triaxial", run_triaxial_command);
}

} // namespace dempnm::app
