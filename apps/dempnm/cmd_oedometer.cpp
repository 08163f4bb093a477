// dempnm oedometer [case.toml] --specimen DIR [--suction S] --out DIR: one-dimensional (K0)
// compression of a prepared specimen in its rigid mould (lab/oedometer.hpp), dry or at a suction.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/lab/oedometer.hpp"
#include "dempnm/lab/process.hpp"
#include "dempnm/lab/water_coupling.hpp"
#include "dempnm/lab/wetting.hpp"

#include <cstdio>
#include <memory>

namespace dempnm::app {
namespace {

void run_oedometer_command(const SpecimenTestOptions& o) {
    const ParamSet params = load_case("oedometer", o.c);
    const lab::OedometerParams op = lab::oedometer_params(params);
    lab::SpecimenTestRun run = specimen_test_run(o);
    const auto water = specimen_test_water(params, o, false); // the rigid mould takes the pull
    lab::check_oedometer(op, run);
    if (o.c.check) {
        std::printf("oedometer: the case and the specimen are valid (--check: nothing run)\n");
        return;
    }
    start_specimen_test(o, params, "oedometer", run);
    const io::JsonObject j = lab::run_oedometer(op, run, water.get());
    const auto plots = std::filesystem::path(o.c.out) / "plots";
    io::ensure_directory(plots);
    lab::run_plot("plot", "plot_oedometer.py",
                  {(std::filesystem::path(o.c.out) / "oedometer.csv").string(), plots.string()},
                  o.c.quiet);
    std::printf("%s\n", j.line().c_str());
}

} // namespace

void register_oedometer(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "oedometer", "One-dimensional (K0) compression of a prepared specimen in its rigid mould "
                     "(constant strain rate, optional unloading); rerun on the same --out to "
                     "resume");
    add_specimen_test_options(cmd, "oedometer", run_oedometer_command);
}

} // namespace dempnm::app
