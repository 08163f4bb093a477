#pragma once
// TOML case files read against a parameter schema. Unknown keys, wrong types and out-of-range values
// are errors naming the file, the line, the key and the allowed range.
#include "dempnm/core/parameters.hpp"

#include <filesystem>

namespace dempnm::io {

/// Read `path` into `params` (which already holds the schema and defaults). Throws InputError.
void read_case_file(const std::filesystem::path& path, ParamSet& params);

/// Same, from TOML text; `name` stands for the file name in messages.
void read_case_text(const std::string& text, const std::string& name, ParamSet& params);

} // namespace dempnm::io
