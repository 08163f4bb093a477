// dempnm wet [case.toml] --specimen DIR --suction S --out DIR: the suction-controlled isotropic
// state of a prepared specimen (issue 9, lab/wet_run.hpp): unload to the net stress, drain the pore
// network to s, set the capillary forces and relax; χ at the end of consolidation.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/lab/wet_run.hpp"

#include <cstdio>

namespace dempnm::app {
namespace {

struct WetOptions {
    CaseOptions c;
    std::string specimen;
    std::string suction; ///< an alias of wetting.suction ("": the case's)
};

void run_wet(const WetOptions& o) {
    ParamSet params = load_case("wet", o.c);
    if (!o.suction.empty())
        params.set_from_text("wetting.suction", o.suction, "--suction");
    lab::check_wet_case(params);
    if (o.specimen.empty())
        throw CLI::RequiredError("--specimen");
    dem::System sys = lab::load_wet_specimen(o.specimen, "--specimen");
    if (o.c.check) {
        std::printf("wet: the case and the specimen are valid (--check: nothing run)\n");
        return;
    }
    lab::WetRun run;
    run.out = required_out(o.c);
    run.specimen = o.specimen;
    run.threads = use_threads(o.c.threads);
    run.quiet = o.c.quiet;
    stop_on_signals();
    std::printf("%s\n", lab::run_wet(params, std::move(sys), run).c_str());
}

} // namespace

void register_wet(CLI::App& app) {
    auto o = std::make_shared<WetOptions>();
    auto* cmd = app.add_subcommand(
        "wet", "Suction-controlled isotropic state of a prepared specimen: unload to the net "
               "stress, drain to the suction, capillary forces, equilibrium, chi");
    add_case_options(cmd, o->c, "wet");
    add_run_options(cmd, o->c);
    cmd->add_option("--specimen", o->specimen, "a 'dempnm prepare' run folder");
    cmd->add_option("--suction", o->suction,
                    "suction s = u_a - u_w [Pa] (overrides the case: wetting.suction)");
    cmd->callback([o] { run_wet(*o); });
}

} // namespace dempnm::app
