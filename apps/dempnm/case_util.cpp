#include "case_util.hpp"

#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/interrupt.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"
#include "dempnm/io/config.hpp"
#include "dempnm/lab/wetting.hpp"

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace dempnm::app {
namespace {

bool g_signal_handlers_allowed = false;

extern "C" void on_stop_signal(int sig) {
    request_stop(sig);
}

std::string range_text(double v) {
    if (std::abs(v) == std::numeric_limits<double>::max())
        return v < 0 ? "-inf" : "inf";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::string range_text(std::int64_t v) {
    return v == std::numeric_limits<std::int64_t>::max() ? "inf" : std::to_string(v);
}

} // namespace

void allow_signal_handlers() {
    g_signal_handlers_allowed = true;
}

void stop_on_signals() {
    if (!g_signal_handlers_allowed)
        return;
    struct sigaction sa = {};
    sa.sa_handler = on_stop_signal;
    sa.sa_flags = SA_RESETHAND; // the second signal ends the process
    sigemptyset(&sa.sa_mask);
    for (const int sig : {SIGINT, SIGTERM}) {
        struct sigaction now = {};
        sigaction(sig, nullptr, &now);
        if (now.sa_handler != SIG_IGN) // an ignored signal (a shell's background job) stays so
            sigaction(sig, &sa, nullptr);
    }
}

void add_case_options(CLI::App* cmd, CaseOptions& o, const std::string& command,
                      const std::string& threads_help) {
    cmd->add_option("case", o.case_path,
                    "TOML case file (see 'dempnm print-defaults " + command + "')")
        ->check(CLI::ExistingFile);
    add_set_option(cmd, o.sets);
    cmd->add_option("--threads", o.threads, threads_help)->check(whole_in(0, 4096));
    cmd->add_flag("--check", o.check, "validate the case and the command line, run nothing");
}

void add_run_options(CLI::App* cmd, CaseOptions& o, const std::string& out_help) {
    cmd->add_option("--out", o.out, out_help + " (required unless --check)");
    cmd->add_flag("--quiet", o.quiet, "no progress output");
}

ParamSet load_case(const std::string& command, const std::string& case_path,
                   const std::vector<std::string>& sets) {
    ParamSet p(case_schema(command));
    if (!case_path.empty())
        io::read_case_file(case_path, p);
    apply_sets(p, sets);
    return p;
}

ParamSet load_case(const std::string& command, const CaseOptions& o) {
    return load_case(command, o.case_path, o.sets);
}

void add_set_option(CLI::App* cmd, std::vector<std::string>& sets) {
    cmd->add_option("--set", sets,
                    "override a case-file parameter, KEY=VALUE (repeatable; e.g. --set "
                    "contact.friction=0.3, --set path.suctions=1e3,2e3)")
        ->type_name("KEY=VALUE")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

void apply_sets(ParamSet& params, const std::vector<std::string>& sets) {
    for (const auto& item : sets) {
        const auto eq = item.find('=');
        if (eq == std::string::npos || eq == 0)
            throw InputError("--set '" + item + "': expected KEY=VALUE, e.g. contact.friction=0.3");
        const std::string key = item.substr(0, eq);
        params.set_from_text(key, item.substr(eq + 1), "--set " + item);
    }
}

const std::string& required_out(const CaseOptions& o) {
    if (o.out.empty())
        throw CLI::RequiredError("--out");
    return o.out;
}

CLI::Validator finite_in(double lo, double hi) {
    const std::string range = "[" + range_text(lo) + ", " + range_text(hi) + "]";
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
                return "found '" + text + "', expected a finite number in " + range;
            return {};
        },
        "FLOAT in " + range);
}

CLI::Validator whole_in(std::int64_t lo, std::int64_t hi) {
    const std::string range = "[" + range_text(lo) + ", " + range_text(hi) + "]";
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            char* end = nullptr;
            errno = 0;
            const long long v = std::strtoll(text.c_str(), &end, 10);
            if (text.empty() || *end != '\0' || errno != 0 || v < lo || v > hi)
                return "found '" + text + "', expected a whole number in " + range;
            return {};
        },
        "INT in " + range);
}

void add_specimen_test_options(CLI::App* cmd, const std::string& command,
                               const std::function<void(const SpecimenTestOptions&)>& run) {
    auto o = std::make_shared<SpecimenTestOptions>();
    add_case_options(cmd, o->c, command);
    add_run_options(cmd, o->c);
    cmd->add_option("--specimen", o->specimen, "a 'dempnm prepare' run folder (required)");
    cmd->add_option("--suction", o->suction,
                    "matric suction [Pa]: the specimen is wetted at s (0: saturated, no capillary "
                    "force); without it the test is dry");
    if (command == "triaxial")
        cmd->add_option("--shared-consolidation", o->shared_consolidation,
                        "a folder shared by tests of this specimen and case (a study's): the "
                        "membrane's seating and the unloading to sigma_3, the same in every such "
                        "test, are read from it when it holds them, else run and written there");
    cmd->callback([o, cmd, run] {
        o->has_suction = cmd->count("--suction") > 0;
        run(*o);
    });
}

lab::SpecimenTestRun specimen_test_run(const SpecimenTestOptions& o) {
    if (o.specimen.empty())
        throw CLI::RequiredError("--specimen");
    if (o.has_suction && !(std::isfinite(o.suction) && o.suction >= 0.0))
        throw InputError("--suction " + std::to_string(o.suction) +
                         ": expected a finite suction >= 0 Pa");
    lab::SpecimenTestRun run;
    run.specimen_dir = o.specimen;
    run.quiet = o.c.quiet;
    run.has_suction = o.has_suction;
    run.suction = o.suction;
    run.shared_consolidation = o.shared_consolidation;
    return run;
}

std::unique_ptr<lab::CapillaryWater>
specimen_test_water(const ParamSet& params, const SpecimenTestOptions& o, bool membrane) {
    if (!o.has_suction)
        return nullptr;
    coupling::CouplingOptions co = coupling::coupling_options(params);
    co.suction = o.suction;
    co.lateral_pull_on_cylinder = !membrane; // else the membrane takes the pull (pore pressure)
    return std::make_unique<lab::CapillaryWater>(
        co, [membrane](const dem::System& s) { return lab::mould_outline(s, membrane); });
}

void start_specimen_test(const SpecimenTestOptions& o, const ParamSet& params,
                         const std::string& command, lab::SpecimenTestRun& run) {
    run.out_dir = required_out(o.c);
    run.threads = use_threads(o.c.threads);
    stop_on_signals();
    run.case_toml = "# dempnm 0.1.0, command '" + command + "', " + std::to_string(run.threads) +
                    " thread(s), --specimen " + o.specimen + "\n" + params.to_toml();
}

} // namespace dempnm::app
