#include "dempnm/io/vtk.hpp"
#include "dempnm/io/vtu_read.hpp"

#include "dempnm/io/atomic_file.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <set>
#include <stdexcept>

namespace dempnm::io {
namespace {

// The raw blocks are the in-memory bytes of the arrays.
static_assert(std::endian::native == std::endian::little, "the VTK writer assumes little-endian");
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

std::string xml_escape(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    for (char c : s) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&apos;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

/// Shortest text that reads back to the same double.
void append_number(std::string& out, double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
}
void append_number(std::string& out, std::int64_t v) {
    char buf[24];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
}
void append_number(std::string& out, std::uint8_t v) {
    append_number(out, std::int64_t{v});
}

std::string number_text(double v) {
    std::string s;
    append_number(s, v);
    return s;
}

/// Points per cell of `type`: exact count (> 0), minimum count (< 0), or 0 for "any, at least 1".
int points_per_cell(std::uint8_t type) {
    switch (type) {
    case vtk_vertex:
        return 1;
    case vtk_line:
        return 2;
    case vtk_triangle:
        return 3;
    case vtk_quad:
    case vtk_tetra:
        return 4;
    case vtk_poly_line:
        return -2;
    case vtk_polygon:
        return -3;
    default:
        return 0;
    }
}

void validate_arrays(const std::vector<VtkArray>& arrays, std::size_t count, const char* what) {
    std::set<std::string> names;
    for (const auto& a : arrays) {
        if (a.name.empty())
            throw std::invalid_argument(std::string("VTK ") + what + " array has no name");
        if (!names.insert(a.name).second)
            throw std::invalid_argument(std::string("VTK ") + what + " array '" + a.name +
                                        "' appears twice");
        if (a.components < 1)
            throw std::invalid_argument(std::string("VTK ") + what + " array '" + a.name +
                                        "' has " + std::to_string(a.components) + " components");
        const std::size_t expected = static_cast<std::size_t>(a.components) * count;
        if (a.values.size() != expected)
            throw std::invalid_argument(std::string("VTK ") + what + " array '" + a.name +
                                        "' has " + std::to_string(a.values.size()) +
                                        " values, expected " + std::to_string(a.components) +
                                        " x " + std::to_string(count) + " = " +
                                        std::to_string(expected));
    }
}

/// A DataArray to write: its XML attributes and its bytes.
struct Block {
    const char* type; // "Float64", "Int64", "UInt8"
    std::string name;
    int components;
    const void* data;
    std::size_t count; // number of values
    std::size_t value_size;
    std::size_t bytes() const { return count * value_size; }
};

Block float_block(const VtkArray& a) {
    return {"Float64", a.name, a.components, a.values.data(), a.values.size(), sizeof(double)};
}

/// The inline text of a block (ascii encoding).
std::string ascii_values(const Block& b) {
    std::string out;
    out.reserve(b.count * 8);
    for (std::size_t i = 0; i < b.count; ++i) {
        out += i % 6 == 0 ? "\n          " : " ";
        if (b.value_size == 1)
            append_number(out, static_cast<const std::uint8_t*>(b.data)[i]);
        else if (b.type[0] == 'I')
            append_number(out, static_cast<const std::int64_t*>(b.data)[i]);
        else
            append_number(out, static_cast<const double*>(b.data)[i]);
    }
    return out;
}

class VtuWriter {
  public:
    explicit VtuWriter(VtkEncoding enc) : enc_(enc) {}

    /// The <DataArray> element of `b`, indented by `pad`; records the block for AppendedData.
    void data_array(std::string& xml, const Block& b, const std::string& pad) {
        xml += pad + "<DataArray type=\"" + b.type + "\" Name=\"" + xml_escape(b.name) + "\"";
        if (b.components != 1)
            xml += " NumberOfComponents=\"" + std::to_string(b.components) + "\"";
        if (enc_ == VtkEncoding::ascii) {
            xml += " format=\"ascii\">" + ascii_values(b) + "\n" + pad + "</DataArray>\n";
            return;
        }
        xml += " format=\"appended\" offset=\"" + std::to_string(offset_) + "\"/>\n";
        offset_ += sizeof(std::uint64_t) + b.bytes();
        blocks_.push_back(b);
    }

    void write_appended(std::ostream& out) const {
        if (enc_ == VtkEncoding::ascii)
            return;
        out << "  <AppendedData encoding=\"raw\">\n   _";
        for (const auto& b : blocks_) {
            const std::uint64_t n = b.bytes();
            out.write(reinterpret_cast<const char*>(&n), sizeof n);
            if (n)
                out.write(static_cast<const char*>(b.data), static_cast<std::streamsize>(n));
        }
        out << "\n  </AppendedData>\n";
    }

  private:
    VtkEncoding enc_;
    std::uint64_t offset_ = 0;
    std::vector<Block> blocks_;
};

} // namespace

void VtkMesh::add_cell(std::uint8_t type, std::initializer_list<std::int64_t> point_ids) {
    connectivity.insert(connectivity.end(), point_ids.begin(), point_ids.end());
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    types.push_back(type);
}

void validate(const VtkMesh& m) {
    const std::size_t ncells = m.types.size();
    if (m.offsets.size() != ncells)
        throw std::invalid_argument("VTK mesh has " + std::to_string(ncells) + " cell types but " +
                                    std::to_string(m.offsets.size()) + " offsets");
    const auto npoints = static_cast<std::int64_t>(m.points.size());
    std::int64_t begin = 0;
    for (std::size_t c = 0; c < ncells; ++c) {
        const std::int64_t end = m.offsets[c];
        const std::int64_t n = end - begin;
        const std::string cell = "VTK cell " + std::to_string(c);
        if (n < 1 || end > static_cast<std::int64_t>(m.connectivity.size()))
            throw std::invalid_argument(cell + ": offset " + std::to_string(end) +
                                        " after offset " + std::to_string(begin) +
                                        ", expected increasing offsets up to the connectivity "
                                        "size " +
                                        std::to_string(m.connectivity.size()));
        const int want = points_per_cell(m.types[c]);
        if (m.types[c] == 0 || (want > 0 && n != want) || (want < 0 && n < -want))
            throw std::invalid_argument(cell + " of type " + std::to_string(int{m.types[c]}) +
                                        " has " + std::to_string(n) + " points");
        for (std::int64_t k = begin; k < end; ++k) {
            const std::int64_t p = m.connectivity[static_cast<std::size_t>(k)];
            if (p < 0 || p >= npoints)
                throw std::invalid_argument(cell + " refers to point " + std::to_string(p) +
                                            ", expected an index in [0, " +
                                            std::to_string(npoints) + ")");
        }
        begin = end;
    }
    if (begin != static_cast<std::int64_t>(m.connectivity.size()))
        throw std::invalid_argument("VTK mesh: the last offset is " + std::to_string(begin) +
                                    " but the connectivity has " +
                                    std::to_string(m.connectivity.size()) + " entries");
    validate_arrays(m.point_data, m.points.size(), "point");
    validate_arrays(m.cell_data, ncells, "cell");
}

void write_vtu(const std::filesystem::path& path, const VtkMesh& mesh) {
    write_vtu(path, mesh, VtkEncoding::raw);
}

namespace {

enum class VtkGrid { unstructured, poly_data };

/// One writer for both file kinds: an UnstructuredGrid has <Cells> (connectivity, offsets,
/// types), a PolyData its polygons in <Polys> (connectivity, offsets).
void write_grid(const std::filesystem::path& path, const VtkMesh& mesh, VtkEncoding encoding,
                VtkGrid grid) {
    validate(mesh);
    const bool poly = grid == VtkGrid::poly_data;
    if (poly)
        for (std::size_t c = 0; c < mesh.types.size(); ++c)
            if (mesh.types[c] != vtk_triangle && mesh.types[c] != vtk_quad &&
                mesh.types[c] != vtk_polygon)
                throw std::invalid_argument("VTK poly data: cell " + std::to_string(c) +
                                            " has type " + std::to_string(int{mesh.types[c]}) +
                                            ", expected a triangle, quad or polygon");
    const char* type = poly ? "PolyData" : "UnstructuredGrid";
    VtuWriter w(encoding);
    std::string xml = std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"") + type +
                      "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n" +
                      "  <" + type + ">\n";
    xml += "    <Piece NumberOfPoints=\"" + std::to_string(mesh.points.size()) +
           (poly ? "\" NumberOfPolys=\"" : "\" NumberOfCells=\"") +
           std::to_string(mesh.cell_count()) + "\">\n";
    const std::string pad = "        ";
    auto section = [&](const char* tag, const std::vector<VtkArray>& arrays) {
        if (arrays.empty())
            return;
        xml += std::string("      <") + tag + ">\n";
        for (const auto& a : arrays)
            w.data_array(xml, float_block(a), pad);
        xml += std::string("      </") + tag + ">\n";
    };
    section("PointData", mesh.point_data);
    section("CellData", mesh.cell_data);
    xml += "      <Points>\n";
    w.data_array(xml,
                 {"Float64", "Points", 3, mesh.points.empty() ? nullptr : mesh.points[0].data(),
                  3 * mesh.points.size(), sizeof(double)},
                 pad);
    const char* cells = poly ? "Polys" : "Cells";
    xml += std::string("      </Points>\n      <") + cells + ">\n";
    w.data_array(xml,
                 {"Int64", "connectivity", 1, mesh.connectivity.data(), mesh.connectivity.size(),
                  sizeof(std::int64_t)},
                 pad);
    w.data_array(
        xml,
        {"Int64", "offsets", 1, mesh.offsets.data(), mesh.offsets.size(), sizeof(std::int64_t)},
        pad);
    if (!poly)
        w.data_array(xml, {"UInt8", "types", 1, mesh.types.data(), mesh.types.size(), 1}, pad);
    xml += std::string("      </") + cells + ">\n    </Piece>\n  </" + type + ">\n";

    AtomicFile f(path);
    auto& out = f.stream();
    out << xml;
    w.write_appended(out);
    out << "</VTKFile>\n";
    f.commit();
}

} // namespace

void write_vtu(const std::filesystem::path& path, const VtkMesh& mesh, VtkEncoding encoding) {
    write_grid(path, mesh, encoding, VtkGrid::unstructured);
}

void write_vtp(const std::filesystem::path& path, const VtkMesh& mesh, VtkEncoding encoding) {
    write_grid(path, mesh, encoding, VtkGrid::poly_data);
}

void write_vtp(const std::filesystem::path& path, const VtkMesh& mesh) {
    write_vtp(path, mesh, VtkEncoding::raw);
}

PvdSeries::PvdSeries(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) {}

void PvdSeries::add(double time, const std::filesystem::path& file_relative_to_pvd) {
    if (!std::isfinite(time))
        throw std::invalid_argument("PVD series '" + path_.string() + "': time " +
                                    number_text(time) + " is not finite");
    if (file_relative_to_pvd.empty() || file_relative_to_pvd.is_absolute())
        throw std::invalid_argument("PVD series '" + path_.string() + "': file '" +
                                    file_relative_to_pvd.string() +
                                    "' must be a path relative to the .pvd");
    entries_.push_back({time, file_relative_to_pvd.generic_string()});
    try {
        write();
    } catch (...) {
        entries_.pop_back(); // the file still lists the previous entries; keep them in step
        throw;
    }
}

void PvdSeries::write() const {
    std::string xml = "<?xml version=\"1.0\"?>\n"
                      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" "
                      "header_type=\"UInt64\">\n"
                      "  <Collection>\n";
    for (const auto& e : entries_)
        xml += "    <DataSet timestep=\"" + number_text(e.time) +
               "\" group=\"\" part=\"0\" file=\"" + xml_escape(e.file) + "\"/>\n";
    xml += "  </Collection>\n</VTKFile>\n";
    write_text_file(path_, xml);
}

void PvdSeries::resume_before(double limit) {
    entries_.clear();
    if (std::filesystem::exists(path_))
        for (const PvdEntry& e : read_pvd(path_))
            if (e.time < limit)
                entries_.push_back(
                    {e.time, e.file.lexically_relative(path_.parent_path()).generic_string()});
    write();
}

VtkMesh point_cloud(const std::vector<Vec3>& points) {
    VtkMesh m;
    m.points = points;
    const std::size_t n = points.size();
    m.connectivity.resize(n);
    m.offsets.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        m.connectivity[i] = static_cast<std::int64_t>(i);
        m.offsets[i] = static_cast<std::int64_t>(i + 1);
    }
    m.types.assign(n, vtk_vertex);
    return m;
}

VtkArray scalar_array(std::string name, std::vector<double> values) {
    return {std::move(name), 1, std::move(values)};
}

VtkArray vector_array(std::string name, const std::vector<Vec3>& values) {
    VtkArray a{std::move(name), 3, {}};
    a.values.reserve(3 * values.size());
    for (const auto& v : values)
        a.values.insert(a.values.end(), {v.x(), v.y(), v.z()});
    return a;
}

} // namespace dempnm::io
