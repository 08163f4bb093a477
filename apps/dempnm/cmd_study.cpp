// dempnm study [case.toml] --out DIR [--specimen DIR] [--jobs N] [--threads T] [--plan|--collect]
// and dempnm run (the same on the demonstration case): the paper's whole programme from one case
// file (lab/study/pipeline.hpp).
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/lab/study/pipeline.hpp"

#include <cstdio>

namespace dempnm::app {
namespace {

struct StudyOptions {
    CaseOptions c;
    lab::StudyRequest r;
};

void run_study(const StudyOptions& o) {
    if (o.r.plan && o.r.collect)
        throw InputError(o.r.command + ": --plan and --collect exclude each other");
    ParamSet params = load_case(o.r.command, o.c);
    if (o.r.particles_given)
        params.set_integer("specimen.particles", o.r.particles, "--particles");
    lab::StudyRequest r = o.r;
    r.case_path = o.c.case_path;
    r.sets = o.c.sets;
    r.threads = o.c.threads;
    r.quiet = o.c.quiet;
    r.out = o.c.out;
    const lab::StudySetup setup = lab::check_study(params, r);
    if (o.c.check) {
        std::printf("study: the case is valid, %zu test(s) (--check: nothing run)\n",
                    setup.suctions.size());
        return;
    }
    (void)required_out(o.c);
    stop_on_signals(); // a stop between the stages and the tests' chunks
    lab::run_study(setup);
}

/// The options of `study` and `run` (the same command on two default cases).
void add_study_options(CLI::App* cmd, const std::shared_ptr<StudyOptions>& o) {
    add_case_options(cmd, o->c, o->r.command,
                     "threads of each test (default study.threads_per_test)");
    add_run_options(cmd, o->c, "study folder");
    cmd->add_option("--specimen", o->r.specimen,
                    "use this prepared specimen (a `dempnm prepare` run folder)");
    cmd->add_option("--jobs", o->r.jobs, "triaxial tests at a time (default study.jobs)")
        ->check(whole_in(1));
    cmd->add_flag("--plan", o->r.plan,
                  "prepare the specimen and the SWRC, write plan.txt (one test command a line) "
                  "and the Slurm job array that runs it (slurm_submit.sh), and stop");
    cmd->add_flag("--collect", o->r.collect,
                  "assemble the finished tests of a planned study into its outputs");
    cmd->callback([o, cmd] {
        o->r.particles_given = o->r.command == "run" && cmd->count("--particles") > 0;
        run_study(*o);
    });
}

} // namespace

void register_study(CLI::App& app) {
    auto o = std::make_shared<StudyOptions>();
    add_study_options(app.add_subcommand("study",
                                         "The paper's study: specimen, SWRC, a triaxial test per "
                                         "suction, χ and a report"),
                      o);
}

void register_run(CLI::App& app) {
    auto o = std::make_shared<StudyOptions>();
    o->r.command = "run";
    auto* cmd = app.add_subcommand(
        "run", "The main job: the paper's study (specimen, SWRC, triaxial tests over suction, χ, "
               "report) at a demonstration size");
    cmd->add_option("--particles", o->r.particles, "number of spheres (default: the demo size)");
    add_study_options(cmd, o);
}

} // namespace dempnm::app
