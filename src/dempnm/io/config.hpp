#pragma once
// TOML case files read against a parameter schema. Unknown keys, wrong types and out-of-range values
// are errors naming the file, the line, the key and the allowed range.
#include "dempnm/core/parameters.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace dempnm::io {

/// Read `path` into `params` (which already holds the schema and defaults). Throws InputError.
void read_case_file(const std::filesystem::path& path, ParamSet& params);

/// Same, from TOML text; `name` stands for the file name in messages.
void read_case_text(const std::string& text, const std::string& name, ParamSet& params);

/// The top-level tables ([section] headers and dotted keys' first parts) of a TOML case file, for
/// commands that need a section per stage. Throws InputError if the file cannot be parsed.
std::vector<std::string> case_file_sections(const std::filesystem::path& path);

} // namespace dempnm::io
