#pragma once
// A small JSON writer for summaries and benchmark lines (no parser needed). Keys keep insertion
// order; doubles are written with 17 significant digits so they read back exactly.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace dempnm::io {

class JsonObject {
  public:
    JsonObject& add(const std::string& key, double value);
    JsonObject& add(const std::string& key, std::int64_t value);
    JsonObject& add(const std::string& key, int value) { return add(key, std::int64_t{value}); }
    JsonObject& add(const std::string& key, std::size_t value) {
        return add(key, static_cast<std::int64_t>(value));
    }
    JsonObject& add(const std::string& key, bool value);
    /// `key: null` (a value that does not apply, e.g. the degree of saturation of a dry test).
    JsonObject& add_null(const std::string& key);
    JsonObject& add(const std::string& key, const std::string& value);
    JsonObject& add(const std::string& key, const char* value) {
        return add(key, std::string(value));
    }
    JsonObject& add(const std::string& key, const JsonObject& value);
    JsonObject& add(const std::string& key, const std::vector<double>& values);
    /// Nested arrays, e.g. a 3×3 tensor row by row.
    JsonObject& add(const std::string& key, const std::vector<std::vector<double>>& rows);

    /// One line, no spaces after separators (for benchmark output).
    std::string line() const;
    /// Indented, one key per line (for summary.json).
    std::string pretty(int indent = 0) const;

  private:
    std::vector<std::pair<std::string, std::string>> items_; // key, encoded value
    std::vector<bool> nested_;
    std::vector<JsonObject> children_;
};

std::string json_number(double v);
std::string json_string(const std::string& s);

} // namespace dempnm::io
