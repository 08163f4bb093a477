// dempnm prepare [case.toml] [--particles N] [--seed S] --out DIR: the specimen of the paper
// (gravity settling in a cylindrical mould, isotropic compression to 80 kPa at e = 0.66;
// lab/prepare_run.hpp).
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/lab/prepare_run.hpp"

#include <cstdio>

namespace dempnm::app {
namespace {

struct PrepareOptions {
    CaseOptions c;
    std::int64_t particles = 0;
    bool particles_given = false; ///< the schema checks the range of --particles
    std::int64_t seed = -1;
};

void run_prepare(const PrepareOptions& o) {
    ParamSet params = load_case("prepare", o.c);
    if (o.particles_given)
        params.set_integer("specimen.particles", o.particles, "--particles");
    if (o.seed >= 0)
        params.set_integer("specimen.seed", o.seed, "--seed");
    lab::check_prepare_case(params); // the whole case, before the run folder is created
    if (o.c.check) {
        std::printf("prepare: the case is valid (--check: nothing run)\n");
        return;
    }
    const std::filesystem::path dir = required_out(o.c);
    const int threads = use_threads(o.c.threads);
    stop_on_signals();
    start_run_folder(dir, params, "prepare", threads);
    const lab::PreparedSpecimen p = lab::prepare_in_folder(params, dir, threads, o.c.quiet);
    std::printf("%s\n", lab::prepared_line(p).c_str());
    lab::check_void_ratio_on_target(p, params);
}

} // namespace

void register_prepare(CLI::App& app) {
    auto o = std::make_shared<PrepareOptions>();
    auto* cmd = app.add_subcommand(
        "prepare", "Prepare a specimen: settle in a mould, compress isotropically to the target "
                   "stress and void ratio");
    add_case_options(cmd, o->c, "prepare");
    add_run_options(cmd, o->c);
    cmd->add_option("--particles", o->particles, "number of spheres (overrides the case)");
    cmd->add_option("--seed", o->seed, "random seed (overrides the case)")->check(whole_in(0));
    cmd->callback([o, cmd] {
        o->particles_given = cmd->count("--particles") > 0;
        run_prepare(*o);
    });
}

} // namespace dempnm::app
