#pragma once
// Reading back the particle snapshots that io/vtk writes (UnstructuredGrid .vtu, raw appended or
// ascii Float64 arrays) and their .pvd series: what the post-processing (lab/localisation) needs.
// Only this writer's layout is supported; anything else is an InputError naming the file and what
// was found.
#include "dempnm/core/types.hpp"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace dempnm::io {

/// The points of a .vtu and its Float64 point-data arrays (components interleaved).
struct VtuPoints {
    std::vector<Vec3> points;
    std::map<std::string, std::vector<double>> arrays;
    std::map<std::string, int> components;

    /// The array `name` with `comps` components per point; InputError naming the file if absent
    /// or of another shape.
    const std::vector<double>& array(const std::string& name, int comps = 1) const;
    std::filesystem::path file;
};

VtuPoints read_vtu_points(const std::filesystem::path& path);

/// One <DataSet> of a .pvd: its time value and the file (resolved against the .pvd's folder).
struct PvdEntry {
    double time = 0;
    std::filesystem::path file;
};

std::vector<PvdEntry> read_pvd(const std::filesystem::path& path);

} // namespace dempnm::io
