#pragma once
// `dempnm swrc` as a function: the soil-water retention curve of a packing's pore network
// (lab/swrc.hpp) into a run folder (run.toml and the files of write_swrc_results).
#include "dempnm/core/parameters.hpp"

#include <filesystem>
#include <string>

namespace dempnm::lab {

/// A packing named in a case file (packing.file, relative) is relative to the case file's folder.
void resolve_packing_path(ParamSet& params, const std::filesystem::path& case_path);

/// The suction path of `dempnm swrc --events` (exact event-driven drainage) or `--suctions LIST`
/// (steps); neither: the case's. Throws InputError when both are given.
void set_swrc_path(ParamSet& params, bool events, const std::string& suctions);

/// Validate the case (swrc schema, packing.file given); throws InputError.
void check_swrc_case(const ParamSet& params);

/// Run the SWRC of the case into `dir`; unless `quiet`, the network and the curve's figures on
/// stderr.
void run_swrc_in_folder(const ParamSet& params, const std::filesystem::path& dir, int threads,
                        bool quiet);

} // namespace dempnm::lab
