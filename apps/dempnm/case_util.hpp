#pragma once
// Shared plumbing of the subcommands: case files, the run folder, thread count, summaries.
#include "dempnm/core/parameters.hpp"
#include "dempnm/lab/specimen_test.hpp"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace dempnm::app {

/// The command's schema with defaults, overridden by `case_path` when it is not empty, then by
/// the `--set key=value` overrides in order.
ParamSet load_case(const std::string& command, const std::string& case_path,
                   const std::vector<std::string>& sets = {});

/// Add the repeatable `--set key=value` option (any key of the command's case file) to `cmd`.
void add_set_option(CLI::App* cmd, std::vector<std::string>& sets);

/// Apply `key=value` overrides to `params`, each typed by the schema; an error names the option,
/// the key, the value and what was expected.
void apply_sets(ParamSet& params, const std::vector<std::string>& sets);

/// Create the run folder and write run.toml: the fully resolved case, the version and the thread
/// count, so that a run can be repeated exactly.
void start_run_folder(const std::filesystem::path& dir, const ParamSet& params,
                      const std::string& command, int threads);

/// The options of a test on a prepared specimen (triaxial, oedometer).
struct SpecimenTestOptions {
    std::string case_path, specimen, out;
    std::vector<std::string> sets;
    double suction = 0.0;
    bool has_suction = false;
    int threads = 0;
    bool quiet = false, check = false;
};
/// Add the case file, --set, --specimen, --suction, --out, --threads, --quiet and --check of the
/// test `command` to `cmd`; `run` is called with the parsed options.
void add_specimen_test_options(CLI::App* cmd, const std::string& command,
                               const std::function<void(const SpecimenTestOptions&)>& run);
/// The run options of the test from `o` (specimen, quiet, suction); throws if --specimen is
/// missing or --suction is given and not a finite value >= 0.
lab::SpecimenTestRun specimen_test_run(const SpecimenTestOptions& o);
/// After the test's checks (not with --check): require --out, set the threads, allow a clean stop
/// on a signal, and record the resolved case `params` of `command` for run.toml.
void start_specimen_test(const SpecimenTestOptions& o, const ParamSet& params,
                         const std::string& command, lab::SpecimenTestRun& run);

/// Set the OpenMP thread count (0 = all cores) and return the count in use.
int use_threads(int requested);

/// The commands that stop cleanly on request (prepare, wet, triaxial, study) call this before their
/// work: where the process's main has allowed it (the CLI, not the Python module, which handles
/// SIGINT itself), the first SIGINT or SIGTERM then asks for a stop (core/interrupt.hpp) and a
/// second one ends the process. A signal the process was started ignoring stays ignored.
void stop_on_signals();
/// Allow stop_on_signals() to install its handlers (the CLI's main).
void allow_signal_handlers();

} // namespace dempnm::app
