#pragma once
// Our own VTK XML writer (no libvtk): UnstructuredGrid .vtu, PolyData .vtp (surfaces) and .pvd
// time series.
// Format (style anchors C6): XML VTK 1.0, byte_order="LittleEndian", header_type="UInt64", every
// DataArray format="appended" in one <AppendedData encoding="raw"> section, each block a UInt64
// byte count followed by the data. Float64 points and data, Int64 connectivity/offsets, UInt8
// types. VtkEncoding::ascii writes the same arrays inline as text, for debugging and tests.
//
// Mistakes of the caller (array sizes, offsets, indices) throw std::invalid_argument before
// anything is written; I/O failures throw dempnm::InputError. Files are written atomically
// (io/atomic_file).
#include "dempnm/core/types.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dempnm::io {

/// A named Float64 array; `values` holds `components` values per point (or cell), interleaved.
struct VtkArray {
    std::string name;
    int components = 1;
    std::vector<double> values;
};

/// VTK cell types used by dempnm (values of vtkCellType.h).
enum VtkCellType : std::uint8_t {
    vtk_vertex = 1,
    vtk_poly_vertex = 2,
    vtk_line = 3,
    vtk_poly_line = 4,
    vtk_triangle = 5,
    vtk_polygon = 7,
    vtk_quad = 9,
    vtk_tetra = 10,
};

/// An unstructured grid, written as a .vtu.
struct VtkMesh {
    std::vector<Vec3> points;
    /// Point indices of all cells, cell after cell; offsets[i] = end index of cell i in
    /// connectivity.
    std::vector<std::int64_t> connectivity, offsets;
    /// One VTK cell type per cell: 1 vertex, 3 line, 10 tetra, 5 triangle, 9 quad.
    std::vector<std::uint8_t> types;
    std::vector<VtkArray> point_data, cell_data;

    std::size_t cell_count() const { return types.size(); }
    /// Append one cell of `type` with the given point indices.
    void add_cell(std::uint8_t type, std::initializer_list<std::int64_t> point_ids);
};

enum class VtkEncoding {
    raw,  ///< appended raw binary (default)
    ascii ///< inline text, for debugging and tests
};

/// Throws std::invalid_argument naming the first inconsistency: offsets not matching types or
/// connectivity, an index outside the points, a cell with the wrong number of points for its type,
/// an array whose length is not components * points (or cells), an empty or repeated array name.
void validate(const VtkMesh& mesh);

/// Write `mesh` as an UnstructuredGrid .vtu (atomic write).
void write_vtu(const std::filesystem::path& path, const VtkMesh& mesh);
void write_vtu(const std::filesystem::path& path, const VtkMesh& mesh, VtkEncoding encoding);
/// Write a surface `mesh` (triangles, quads, polygons only; else std::invalid_argument) as a
/// PolyData .vtp with its cells in <Polys> (atomic write).
void write_vtp(const std::filesystem::path& path, const VtkMesh& mesh);
void write_vtp(const std::filesystem::path& path, const VtkMesh& mesh, VtkEncoding encoding);

/// A .pvd collection: one <DataSet timestep="..." group="" part="0" file="..."/> per add().
class PvdSeries {
  public:
    /// Starts an empty series; nothing is written until the first add().
    explicit PvdSeries(std::filesystem::path pvd_path);

    /// Append an entry and rewrite the .pvd atomically. `time` is what ParaView shows as time
    /// (physical time in s, or strain: the caller's choice); it must be finite. The file name is
    /// relative to the folder of the .pvd and written with '/' separators.
    void add(double time, const std::filesystem::path& file_relative_to_pvd);

    /// A resumed run: take over the entries of the existing .pvd (if any) whose time is below
    /// `limit` (those the run wrote before its checkpoint) and rewrite it with them only.
    void resume_before(double limit);

    const std::filesystem::path& path() const { return path_; }
    std::size_t size() const { return entries_.size(); }

  private:
    struct Entry {
        double time;
        std::string file;
    };
    void write() const;
    std::filesystem::path path_;
    std::vector<Entry> entries_;
};

// Convenience helpers.

/// One VTK_VERTEX cell per point (particles, ParaView's Point Gaussian representation).
VtkMesh point_cloud(const std::vector<Vec3>& points);
/// A one-component array.
VtkArray scalar_array(std::string name, std::vector<double> values);
/// A three-component array from vectors.
VtkArray vector_array(std::string name, const std::vector<Vec3>& values);

} // namespace dempnm::io
