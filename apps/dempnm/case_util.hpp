#pragma once
// Shared plumbing of the subcommands: the options every case-reading command shares, case files,
// number checks, signals. The work itself is in lab/ (each command calls one function there).
#include "dempnm/core/parameters.hpp"
#include "dempnm/lab/run_folder.hpp"
#include "dempnm/lab/specimen_test.hpp"
#include "dempnm/lab/water_coupling.hpp"

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace dempnm::app {

using lab::start_run_folder;
using lab::use_threads;

/// The options of a command that reads a case: the case file, --set, --threads, --check and,
/// for a command that writes a run folder, --out and --quiet.
struct CaseOptions {
    std::string case_path;
    std::vector<std::string> sets;
    std::string out;
    int threads = 0;
    bool quiet = false, check = false;
};

/// Add the positional case file (of `command`'s schema), --set, --threads (`threads_help`) and
/// --check to `cmd`.
void add_case_options(CLI::App* cmd, CaseOptions& o, const std::string& command,
                      const std::string& threads_help = "OpenMP threads (0 = all cores)");
/// Add --out (required unless --check) and --quiet to `cmd`.
void add_run_options(CLI::App* cmd, CaseOptions& o, const std::string& out_help = "run folder");

/// The command's schema with defaults, overridden by `case_path` when it is not empty, then by
/// the `--set key=value` overrides in order.
ParamSet load_case(const std::string& command, const std::string& case_path,
                   const std::vector<std::string>& sets = {});
ParamSet load_case(const std::string& command, const CaseOptions& o);

/// Add the repeatable `--set key=value` option (any key of the command's case file) to `cmd`.
void add_set_option(CLI::App* cmd, std::vector<std::string>& sets);

/// Apply `key=value` overrides to `params`, each typed by the schema; an error names the option,
/// the key, the value and what was expected.
void apply_sets(ParamSet& params, const std::vector<std::string>& sets);

/// The run folder of --out: throws CLI's "--out is required" when it was not given.
const std::string& required_out(const CaseOptions& o);

/// A number option's check: a finite number in [lo, hi]; the error names the option, the value
/// found and the range expected.
CLI::Validator finite_in(double lo = -std::numeric_limits<double>::max(),
                         double hi = std::numeric_limits<double>::max());
/// A count option's check: a whole number in [lo, hi], with the same kind of error.
CLI::Validator whole_in(std::int64_t lo,
                        std::int64_t hi = std::numeric_limits<std::int64_t>::max());

/// The options of a test on a prepared specimen (triaxial, oedometer): the case options, and
/// --specimen and --suction.
struct SpecimenTestOptions {
    CaseOptions c;
    std::string specimen;
    double suction = 0.0;
    bool has_suction = false;
    std::string shared_consolidation; ///< triaxial only (lab::SpecimenTestRun)
};
/// Add the case options, --out, --quiet, --specimen and --suction of the test `command` to
/// `cmd`; `run` is called with the parsed options.
void add_specimen_test_options(CLI::App* cmd, const std::string& command,
                               const std::function<void(const SpecimenTestOptions&)>& run);
/// The run options of the test from `o` (specimen, quiet, suction); throws if --specimen is
/// missing or --suction is given and not a finite value >= 0.
lab::SpecimenTestRun specimen_test_run(const SpecimenTestOptions& o);
/// The water coupling of a wet test (--suction given; nullptr for a dry one) from the case's
/// coupling keys: the membrane (`membrane`) or else the rigid mould takes the water's lateral pull.
std::unique_ptr<lab::CapillaryWater>
specimen_test_water(const ParamSet& params, const SpecimenTestOptions& o, bool membrane);
/// After the test's checks (not with --check): require --out, set the threads, allow a clean stop
/// on a signal, and record the resolved case `params` of `command` for run.toml.
void start_specimen_test(const SpecimenTestOptions& o, const ParamSet& params,
                         const std::string& command, lab::SpecimenTestRun& run);

/// The commands that stop cleanly on request (prepare, wet, triaxial, study) call this before their
/// work: where the process's main has allowed it (the CLI, not the Python module, which handles
/// SIGINT itself), the first SIGINT or SIGTERM then asks for a stop (core/interrupt.hpp) and a
/// second one ends the process. A signal the process was started ignoring stays ignored.
void stop_on_signals();
/// Allow stop_on_signals() to install its handlers (the CLI's main).
void allow_signal_handlers();

} // namespace dempnm::app
