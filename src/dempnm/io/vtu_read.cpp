#include "dempnm/io/vtu_read.hpp"

#include "dempnm/core/error.hpp"

#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace dempnm::io {
namespace {

std::string read_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path.string() + ": cannot open the file (expected a dempnm snapshot)");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// The value of attribute `name` in the tag text [begin, end), or "" if absent.
std::string attribute(const std::string& s, std::size_t begin, std::size_t end,
                      const std::string& name) {
    const std::string key = " " + name + "=\"";
    const std::size_t at = s.find(key, begin);
    if (at == std::string::npos || at >= end)
        return {};
    const std::size_t v = at + key.size();
    const std::size_t close = s.find('"', v);
    if (close == std::string::npos || close > end)
        return {};
    return s.substr(v, close - v);
}

double parse_double(const std::string& text, const std::filesystem::path& file,
                    const std::string& what) {
    double v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size())
        throw InputError(file.string() + ": " + what + " is '" + text + "', expected a number");
    return v;
}

} // namespace

const std::vector<double>& VtuPoints::array(const std::string& name, int comps) const {
    const auto it = arrays.find(name);
    if (it == arrays.end())
        throw InputError(file.string() + ": no point-data array '" + name +
                         "' (expected a dempnm particle snapshot)");
    if (components.at(name) != comps || it->second.size() != points.size() * comps)
        throw InputError(
            file.string() + ": array '" + name + "' has " + std::to_string(components.at(name)) +
            " component(s) and " + std::to_string(it->second.size()) + " values, expected " +
            std::to_string(comps) + " per point for " + std::to_string(points.size()) + " points");
    return it->second;
}

VtuPoints read_vtu_points(const std::filesystem::path& path) {
    const std::string s = read_file(path);
    VtuPoints out;
    out.file = path;
    const std::size_t piece = s.find("<Piece ");
    if (s.find("type=\"UnstructuredGrid\"") == std::string::npos || piece == std::string::npos)
        throw InputError(path.string() + ": not an UnstructuredGrid .vtu with a <Piece>");
    const std::size_t piece_end = s.find('>', piece);
    const double n_points =
        parse_double(attribute(s, piece, piece_end, "NumberOfPoints"), path, "NumberOfPoints");
    const auto n = static_cast<std::size_t>(n_points);
    const std::size_t appended_tag = s.find("<AppendedData");
    std::size_t base = std::string::npos;
    if (appended_tag != std::string::npos) {
        const std::size_t underscore = s.find('_', s.find('>', appended_tag));
        if (underscore == std::string::npos)
            throw InputError(path.string() + ": <AppendedData> without its '_' marker");
        base = underscore + 1;
    }
    const std::size_t cells = s.find("<Cells>");
    std::size_t at = piece_end;
    while ((at = s.find("<DataArray ", at)) != std::string::npos &&
           (cells == std::string::npos || at < cells)) {
        const std::size_t tag_end = s.find('>', at);
        const std::string name = attribute(s, at, tag_end, "Name");
        const std::string type = attribute(s, at, tag_end, "type");
        const std::string format = attribute(s, at, tag_end, "format");
        const std::string comps_text = attribute(s, at, tag_end, "NumberOfComponents");
        const int comps =
            comps_text.empty() ? 1 : static_cast<int>(parse_double(comps_text, path, name));
        if (type != "Float64")
            throw InputError(path.string() + ": array '" + name + "' is of type '" + type +
                             "', expected Float64");
        std::vector<double> values;
        if (format == "appended") {
            if (base == std::string::npos)
                throw InputError(path.string() + ": array '" + name +
                                 "' is appended but the file has no <AppendedData>");
            const auto offset = static_cast<std::size_t>(
                parse_double(attribute(s, at, tag_end, "offset"), path, name + " offset"));
            std::uint64_t bytes = 0;
            if (base + offset + sizeof bytes > s.size())
                throw InputError(path.string() + ": array '" + name + "' starts past the file");
            std::memcpy(&bytes, s.data() + base + offset, sizeof bytes);
            if (bytes % sizeof(double) != 0 || base + offset + sizeof bytes + bytes > s.size())
                throw InputError(path.string() + ": array '" + name + "' has " +
                                 std::to_string(bytes) + " bytes, past the file's end");
            values.resize(bytes / sizeof(double));
            if (bytes > 0)
                std::memcpy(values.data(), s.data() + base + offset + sizeof bytes, bytes);
        } else if (format == "ascii") {
            const std::size_t close = s.find("</DataArray>", tag_end);
            std::istringstream in(s.substr(tag_end + 1, close - tag_end - 1));
            std::string word;
            while (in >> word)
                values.push_back(parse_double(word, path, "a value of '" + name + "'"));
        } else {
            throw InputError(path.string() + ": array '" + name + "' has format '" + format +
                             "', expected appended or ascii");
        }
        if (values.size() != n * static_cast<std::size_t>(comps))
            throw InputError(path.string() + ": array '" + name + "' has " +
                             std::to_string(values.size()) + " values, expected " +
                             std::to_string(n * static_cast<std::size_t>(comps)));
        if (name == "Points") {
            out.points.resize(n);
            for (std::size_t i = 0; i < n; ++i)
                out.points[i] = Vec3(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
        } else {
            out.components[name] = comps;
            out.arrays[name] = std::move(values);
        }
        at = tag_end;
    }
    if (out.points.size() != n)
        throw InputError(path.string() + ": no Points array for its " + std::to_string(n) +
                         " points");
    return out;
}

std::vector<PvdEntry> read_pvd(const std::filesystem::path& path) {
    const std::string s = read_file(path);
    std::vector<PvdEntry> out;
    std::size_t at = 0;
    while ((at = s.find("<DataSet ", at)) != std::string::npos) {
        const std::size_t end = s.find('>', at);
        PvdEntry e;
        e.time = parse_double(attribute(s, at, end, "timestep"), path, "a timestep");
        const std::string file = attribute(s, at, end, "file");
        if (file.empty())
            throw InputError(path.string() + ": a <DataSet> without a file");
        e.file = path.parent_path() / file;
        out.push_back(std::move(e));
        at = end;
    }
    return out;
}

} // namespace dempnm::io
