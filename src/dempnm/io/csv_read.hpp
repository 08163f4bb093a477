#pragma once
// Reading back the CSV tables that dempnm writes (a header line, then rows of numbers and plain
// words; no quoting: no cell holds a comma). One reader for every table read back by lab/.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace dempnm::io {

/// The cells of one CSV line, split at every comma ('\r' dropped): "a,,b" gives {"a", "", "b"}.
std::vector<std::string> split_csv_line(const std::string& line);

/// A cell as a number: NaN when it is empty or does not start with a number.
double csv_number(const std::string& cell);

/// The columns of a CSV file by header name, each a column of numbers (csv_number of its cells;
/// a short row gives NaN). Blank lines are skipped. Throws InputError naming the file when it
/// cannot be opened or has no header.
std::map<std::string, std::vector<double>> read_csv_columns(const std::filesystem::path& file);

/// The header and the last non-blank line of a CSV file, split; both empty when the file does not
/// open or has no row (a table still being written).
std::pair<std::vector<std::string>, std::vector<std::string>>
read_csv_last_row(const std::filesystem::path& file);

} // namespace dempnm::io
