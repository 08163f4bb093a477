#pragma once
// A small JSON reader for the summaries dempnm writes itself (summary.json of a test read back by
// a study): objects, arrays, numbers, strings, true/false/null. Malformed text throws InputError
// naming the source and the offset.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace dempnm::io {

struct JsonValue {
    enum class Type { null, boolean, number, string, array, object };
    Type type = Type::null;
    bool boolean = false;
    double number = 0.0;
    std::string text;
    std::vector<JsonValue> items;             ///< array
    std::map<std::string, JsonValue> members; ///< object

    /// The value at a dotted path ("peak.deviator_stress_Pa"), nullptr if absent.
    const JsonValue* find(const std::string& path) const;
    /// The number at a path; NaN when absent, null or not a number.
    double number_at(const std::string& path) const;
};

JsonValue parse_json(const std::string& text, const std::string& name);
/// Read and parse a file; throws InputError if it cannot be read or parsed.
JsonValue read_json_file(const std::filesystem::path& path);

} // namespace dempnm::io
