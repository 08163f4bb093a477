#pragma once
// Shared plumbing of the subcommands: case files, the run folder, thread count, summaries.
#include "dempnm/core/parameters.hpp"

#include <filesystem>
#include <string>

namespace dempnm::app {

/// The command's schema with defaults, overridden by `case_path` when it is not empty.
ParamSet load_case(const std::string& command, const std::string& case_path);

/// Create the run folder and write run.toml: the fully resolved case, the version and the thread
/// count, so that a run can be repeated exactly.
void start_run_folder(const std::filesystem::path& dir, const ParamSet& params,
                      const std::string& command, int threads);

/// Set the OpenMP thread count (0 = all cores) and return the count in use.
int use_threads(int requested);

} // namespace dempnm::app
