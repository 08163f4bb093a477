#include "dempnm/io/packing_csv.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/io/atomic_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dempnm::io {
namespace {

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, ',')) out.push_back(trim(cell));
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}

} // namespace

Packing read_packing_csv(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path.string() + ": cannot open packing file");
    return read_packing_csv(in, path.string());
}

Packing read_packing_csv(std::istream& in, const std::string& where) {
    std::string line;
    std::size_t line_no = 0;
    // Header: the first non-blank line.
    bool have_header = false;
    while (!have_header && std::getline(in, line)) {
        ++line_no;
        have_header = !trim(line).empty();
    }
    if (!have_header)
        throw InputError(where + ":" + std::to_string(std::max<std::size_t>(line_no, 1)) +
                         ": packing file is empty, expected the header 'x,y,z,r'");
    const auto header = split(line);
    if (header.size() < 4 || header[0] != "x" || header[1] != "y" || header[2] != "z" ||
        header[3] != "r")
        throw InputError(where + ":" + std::to_string(line_no) + ": header is '" + trim(line) +
                         "', expected it to start with 'x,y,z,r'");
    Packing p;
    p.extra_names.assign(header.begin() + 4, header.end());
    p.extra_values.resize(p.extra_names.size());
    const std::size_t ncol = header.size();
    std::vector<double> v(ncol);
    while (std::getline(in, line)) {
        ++line_no;
        if (trim(line).empty()) continue;
        const auto cells = split(line);
        const std::string at = where + ":" + std::to_string(line_no) + ": ";
        if (cells.size() != ncol)
            throw InputError(at + "found " + std::to_string(cells.size()) + " values, expected " +
                             std::to_string(ncol) + " (one per header column)");
        for (std::size_t c = 0; c < ncol; ++c) {
            const std::string& s = cells[c];
            const char* b = s.data();
            const char* e = s.data() + s.size();
            // from_chars takes no leading '+', which other tools write ("%+e").
            if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') ++b;
            auto [ptr, ec] = std::from_chars(b, e, v[c]);
            if (s.empty() || ec != std::errc() || ptr != e)
                throw InputError(at + "column '" + header[c] + "' is '" + s +
                                 "', expected a number");
            if (!std::isfinite(v[c]))
                throw InputError(at + "column '" + header[c] + "' is '" + s +
                                 "', expected a finite number");
        }
        if (!(v[3] > 0.0))
            throw InputError(at + "radius is " + cells[3] + ", expected a positive number");
        p.centres.emplace_back(v[0], v[1], v[2]);
        p.radii.push_back(v[3]);
        for (std::size_t c = 4; c < ncol; ++c) p.extra_values[c - 4].push_back(v[c]);
    }
    if (p.radii.empty())
        throw InputError(where + ":" + std::to_string(line_no) +
                         ": packing file has no spheres after the header");
    return p;
}

void write_packing_csv(const std::filesystem::path& path, const Packing& p) {
    if (p.centres.size() != p.radii.size() || p.extra_names.size() != p.extra_values.size())
        throw std::invalid_argument("write_packing_csv: inconsistent packing sizes");
    for (const auto& col : p.extra_values)
        if (col.size() != p.size())
            throw std::invalid_argument("write_packing_csv: an extra column has " +
                                        std::to_string(col.size()) + " values for " +
                                        std::to_string(p.size()) + " spheres");
    AtomicFile f(path);
    auto& out = f.stream();
    out << "x,y,z,r";
    for (const auto& n : p.extra_names) out << ',' << n;
    out << '\n';
    char buf[32];
    auto put = [&](double x) {
        auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
        (void)ec;
        out.write(buf, ptr - buf);
    };
    for (std::size_t i = 0; i < p.size(); ++i) {
        put(p.centres[i].x());
        out << ',';
        put(p.centres[i].y());
        out << ',';
        put(p.centres[i].z());
        out << ',';
        put(p.radii[i]);
        for (const auto& col : p.extra_values) {
            out << ',';
            put(col[i]);
        }
        out << '\n';
    }
    f.commit();
}

} // namespace dempnm::io
