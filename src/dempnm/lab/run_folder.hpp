#pragma once
// What every run of a lab test does first: the thread count and the run folder's run.toml.
#include "dempnm/core/parameters.hpp"

#include <filesystem>
#include <string>

namespace dempnm::lab {

/// Create the run folder and write run.toml: the fully resolved case, the version and the thread
/// count, so that a run can be repeated exactly.
void start_run_folder(const std::filesystem::path& dir, const ParamSet& params,
                      const std::string& command, int threads);

/// Set the OpenMP thread count (0 = all cores) and return the count in use.
int use_threads(int requested);

} // namespace dempnm::lab
