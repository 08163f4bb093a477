#pragma once
// Packing files: CSV with the header `x,y,z,r` (metres). Extra columns are allowed and kept (by name)
// so that writing a packing back keeps them. Any error names the file and line.
#include "dempnm/core/types.hpp"

#include <filesystem>
#include <istream>
#include <string>
#include <vector>

namespace dempnm::io {

struct Packing {
    std::vector<Vec3> centres;
    std::vector<double> radii;
    /// Extra columns after x,y,z,r: names and values (one vector per column, one value per sphere).
    std::vector<std::string> extra_names;
    std::vector<std::vector<double>> extra_values;

    std::size_t size() const { return radii.size(); }
};

/// Read a packing; throws InputError("file:line: ...") on a wrong header, a malformed line, a
/// non-finite coordinate or a non-positive/non-finite radius, or an empty file.
Packing read_packing_csv(const std::filesystem::path& path);
/// Same, from a stream; `where` stands for the file name in messages.
Packing read_packing_csv(std::istream& in, const std::string& where);

/// Write a packing atomically with the shortest digits that read back bit for bit. Throws
/// std::invalid_argument if the column sizes disagree.
void write_packing_csv(const std::filesystem::path& path, const Packing& packing);

} // namespace dempnm::io
