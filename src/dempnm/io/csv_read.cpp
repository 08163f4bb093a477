#include "dempnm/io/csv_read.hpp"

#include "dempnm/core/error.hpp"

#include <cstdlib>
#include <fstream>
#include <limits>

namespace dempnm::io {

std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : line) {
        if (c == ',') {
            out.push_back(cur);
            cur.clear();
        } else if (c != '\r') {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

double csv_number(const std::string& cell) {
    if (cell.empty())
        return std::numeric_limits<double>::quiet_NaN();
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    return end == cell.c_str() ? std::numeric_limits<double>::quiet_NaN() : v;
}

std::map<std::string, std::vector<double>> read_csv_columns(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in)
        throw InputError(file.string() + ": cannot open");
    std::string line;
    if (!std::getline(in, line))
        throw InputError(file.string() + ": empty, expected a header");
    const auto header = split_csv_line(line);
    std::map<std::string, std::vector<double>> cols;
    for (const auto& h : header)
        cols[h];
    while (std::getline(in, line)) {
        if (line.empty())
            continue;
        const auto cells = split_csv_line(line);
        for (std::size_t i = 0; i < header.size(); ++i)
            cols[header[i]].push_back(i < cells.size() ? csv_number(cells[i])
                                                       : std::numeric_limits<double>::quiet_NaN());
    }
    return cols;
}

std::pair<std::vector<std::string>, std::vector<std::string>>
read_csv_last_row(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in)
        return {};
    std::string line, last, header;
    std::getline(in, header);
    while (std::getline(in, line))
        if (!line.empty())
            last = line;
    if (last.empty())
        return {};
    return {split_csv_line(header), split_csv_line(last)};
}

} // namespace dempnm::io
