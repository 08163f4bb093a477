// The VTK writer read back by a tiny reader of our own format (style anchors C8 item 10): the XML
// header gives the array names, types and offsets; the AppendedData section holds UInt64-counted
// raw blocks. Everything must come back bit for bit.
#include "dempnm/core/error.hpp"
#include "dempnm/io/vtk.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace fs = std::filesystem;
using dempnm::Vec3;
using namespace dempnm::io;

namespace {

// --- A tiny reader for the files we write ------------------------------------------------------

std::string read_all(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string xml_unescape(const std::string& s) {
    static const std::pair<const char*, char> entities[] = {
        {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
    std::string out;
    for (std::size_t i = 0; i < s.size();) {
        bool done = false;
        for (const auto& [text, c] : entities) {
            const std::size_t n = std::strlen(text);
            if (s.compare(i, n, text) == 0) {
                out += c;
                i += n;
                done = true;
                break;
            }
        }
        if (!done)
            out += s[i++];
    }
    return out;
}

struct Tag {
    std::string name;
    std::map<std::string, std::string> attrs;
    bool closing = false, self_closing = false;
    std::size_t end = 0; // index just after '>'
};

/// Parse the tag starting at `pos` (which holds '<').
Tag parse_tag(const std::string& s, std::size_t pos) {
    Tag t;
    const std::size_t close = s.find('>', pos);
    if (close == std::string::npos)
        throw std::runtime_error("unterminated tag");
    t.end = close + 1;
    std::string body = s.substr(pos + 1, close - pos - 1);
    if (!body.empty() && body.back() == '/') {
        t.self_closing = true;
        body.pop_back();
    }
    if (!body.empty() && body[0] == '/') {
        t.closing = true;
        body.erase(0, 1);
    }
    std::size_t i = body.find_first_of(" \n");
    t.name = body.substr(0, i);
    while (i != std::string::npos && i < body.size()) {
        const std::size_t k = body.find_first_not_of(" \n", i);
        if (k == std::string::npos)
            break;
        const std::size_t eq = body.find('=', k);
        const std::size_t q1 = body.find('"', eq);
        const std::size_t q2 = body.find('"', q1 + 1);
        if (eq == std::string::npos || q1 != eq + 1 || q2 == std::string::npos)
            throw std::runtime_error("bad attribute in <" + t.name + ">");
        t.attrs[body.substr(k, eq - k)] = xml_unescape(body.substr(q1 + 1, q2 - q1 - 1));
        i = q2 + 1;
    }
    return t;
}

struct ReadArray {
    std::string parent; // PointData, CellData, Points, Cells
    std::map<std::string, std::string> attrs;
    std::string bytes; // raw: the block; ascii: the inline text
};

struct ReadVtu {
    std::map<std::string, std::string> file_attrs, piece_attrs, appended_attrs;
    std::vector<ReadArray> arrays;
    bool has_appended = false;

    const ReadArray& get(const std::string& parent, const std::string& name) const {
        for (const auto& a : arrays)
            if (a.parent == parent && a.attrs.at("Name") == name)
                return a;
        throw std::runtime_error("no array " + parent + "/" + name);
    }
    template <class T>
    std::vector<T> values(const std::string& parent, const std::string& name) const {
        const ReadArray& a = get(parent, name);
        std::vector<T> out;
        if (a.attrs.at("format") == "appended") {
            if (a.bytes.size() % sizeof(T) != 0)
                throw std::runtime_error("block size");
            out.resize(a.bytes.size() / sizeof(T));
            if (!out.empty())
                std::memcpy(out.data(), a.bytes.data(), a.bytes.size());
            return out;
        }
        std::istringstream in(a.bytes);
        std::string word;
        while (in >> word) {
            T v{};
            if constexpr (std::is_same_v<T, std::uint8_t>) {
                int i = 0;
                std::from_chars(word.data(), word.data() + word.size(), i);
                v = static_cast<std::uint8_t>(i);
            } else {
                const auto res = std::from_chars(word.data(), word.data() + word.size(), v);
                if (res.ec != std::errc() || res.ptr != word.data() + word.size())
                    throw std::runtime_error("bad number '" + word + "'");
            }
            out.push_back(v);
        }
        return out;
    }
};

/// Read a .vtu that we wrote: XML header, then (raw encoding) AppendedData.
ReadVtu read_vtu(const fs::path& path) {
    const std::string s = read_all(path);
    ReadVtu r;
    std::vector<std::string> stack;
    std::size_t pos = s.find('<');
    std::size_t data_base = std::string::npos;
    std::vector<std::size_t> appended; // indices into r.arrays
    while (pos != std::string::npos) {
        if (s.compare(pos, 2, "<?") == 0) {
            pos = s.find('<', s.find("?>", pos));
            continue;
        }
        Tag t = parse_tag(s, pos);
        if (t.closing) {
            if (stack.empty() || stack.back() != t.name)
                throw std::runtime_error("mismatched </" + t.name + ">");
            stack.pop_back();
            pos = s.find('<', t.end);
            continue;
        }
        if (t.name == "VTKFile")
            r.file_attrs = t.attrs;
        if (t.name == "Piece")
            r.piece_attrs = t.attrs;
        if (t.name == "DataArray") {
            ReadArray a{stack.empty() ? "" : stack.back(), t.attrs, {}};
            if (a.attrs.at("format") == "ascii") {
                const std::size_t end = s.find("</DataArray>", t.end);
                a.bytes = s.substr(t.end, end - t.end);
                t.end = end; // the closing tag is parsed next
            } else {
                appended.push_back(r.arrays.size());
            }
            r.arrays.push_back(std::move(a));
        }
        if (t.name == "AppendedData") {
            r.has_appended = true;
            r.appended_attrs = t.attrs;
            const std::size_t underscore = s.find('_', t.end);
            if (s.find_first_not_of(" \n", t.end) != underscore)
                throw std::runtime_error("AppendedData does not start with '_'");
            data_base = underscore + 1;
            // Walk the blocks in offset order; each must follow the previous one.
            std::uint64_t expected_offset = 0;
            for (std::size_t idx : appended) {
                ReadArray& a = r.arrays[idx];
                const std::uint64_t off = std::stoull(a.attrs.at("offset"));
                if (off != expected_offset)
                    throw std::runtime_error("offsets are not contiguous");
                std::uint64_t n = 0;
                std::memcpy(&n, s.data() + data_base + off, sizeof n);
                a.bytes = s.substr(data_base + off + sizeof n, n);
                if (a.bytes.size() != n)
                    throw std::runtime_error("block runs past the file");
                expected_offset = off + sizeof n + n;
            }
            pos = s.find("</AppendedData>", data_base + expected_offset);
            if (pos != data_base + expected_offset + 3) // "\n  </AppendedData>"
                throw std::runtime_error("unexpected bytes after the last block");
            stack.push_back(t.name);
            continue;
        }
        if (!t.self_closing)
            stack.push_back(t.name);
        pos = s.find('<', t.end);
    }
    if (!stack.empty())
        throw std::runtime_error("unclosed <" + stack.back() + ">");
    if (!appended.empty() && data_base == std::string::npos)
        throw std::runtime_error("appended arrays but no AppendedData");
    return r;
}

template <class T> bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

std::vector<double> flatten(const std::vector<Vec3>& p) {
    std::vector<double> out;
    for (const auto& v : p)
        out.insert(out.end(), {v.x(), v.y(), v.z()});
    return out;
}

class VtkTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("dempnm_vtk_test_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    /// Names of the files in the test folder (to catch left-over temporaries).
    std::vector<std::string> listing() const {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(dir_))
            out.push_back(e.path().filename().string());
        std::sort(out.begin(), out.end());
        return out;
    }
    fs::path dir_;
};

/// Five points, one cell of each type dempnm uses, and awkward doubles in the data.
VtkMesh mixed_mesh(bool with_nan) {
    VtkMesh m;
    m.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1),
                Vec3(0.1, -2.5e-300, 1.7976931348623157e308)};
    m.add_cell(vtk_tetra, {0, 1, 2, 3});
    m.add_cell(vtk_triangle, {1, 2, 3});
    m.add_cell(vtk_quad, {0, 1, 4, 2});
    m.add_cell(vtk_line, {3, 4});
    m.add_cell(vtk_vertex, {4});
    const double nan = with_nan ? std::numeric_limits<double>::quiet_NaN() : 7.0;
    m.point_data.push_back(scalar_array("radius", {1e-3, 5e-324, -0.0, dempnm::pi, nan}));
    m.point_data.push_back(vector_array(
        "velocity", {Vec3(1, 2, 3), Vec3(-1, 0.1, 1e10), Vec3(0, 0, 0), Vec3(1.0 / 3, 2.0 / 3, 1),
                     Vec3(std::numeric_limits<double>::infinity(), -1e-9, 4)}));
    VtkArray stress{"stress & <strain>", 9, {}};
    for (int i = 0; i < 45; ++i)
        stress.values.push_back(std::sqrt(i + 0.5));
    m.point_data.push_back(stress);
    m.cell_data.push_back(scalar_array("saturation", {0.0, 0.25, 0.5, 1.0, 0.1}));
    m.cell_data.push_back(scalar_array("phase", {1, 2, 3, 4, 5}));
    return m;
}

void expect_round_trip(const VtkMesh& m, const ReadVtu& r) {
    EXPECT_EQ(r.piece_attrs.at("NumberOfPoints"), std::to_string(m.points.size()));
    EXPECT_EQ(r.piece_attrs.at("NumberOfCells"), std::to_string(m.cell_count()));
    EXPECT_TRUE(same_bits(r.values<double>("Points", "Points"), flatten(m.points)));
    EXPECT_TRUE(same_bits(r.values<std::int64_t>("Cells", "connectivity"), m.connectivity));
    EXPECT_TRUE(same_bits(r.values<std::int64_t>("Cells", "offsets"), m.offsets));
    EXPECT_TRUE(same_bits(r.values<std::uint8_t>("Cells", "types"), m.types));
    EXPECT_EQ(r.get("Points", "Points").attrs.at("NumberOfComponents"), "3");
    EXPECT_EQ(r.get("Points", "Points").attrs.at("type"), "Float64");
    EXPECT_EQ(r.get("Cells", "connectivity").attrs.at("type"), "Int64");
    EXPECT_EQ(r.get("Cells", "offsets").attrs.at("type"), "Int64");
    EXPECT_EQ(r.get("Cells", "types").attrs.at("type"), "UInt8");
    for (const auto& [parent, arrays] :
         {std::pair{"PointData", &m.point_data}, std::pair{"CellData", &m.cell_data}}) {
        for (const auto& a : *arrays) {
            SCOPED_TRACE(a.name);
            const ReadArray& ra = r.get(parent, a.name);
            EXPECT_EQ(ra.attrs.at("type"), "Float64");
            const auto it = ra.attrs.find("NumberOfComponents");
            EXPECT_EQ(it == ra.attrs.end() ? 1 : std::stoi(it->second), a.components);
            EXPECT_TRUE(same_bits(r.values<double>(parent, a.name), a.values));
        }
    }
}

} // namespace

TEST_F(VtkTest, RawRoundTripIsBitExact) {
    const VtkMesh m = mixed_mesh(true);
    const fs::path p = dir_ / "mesh.vtu";
    write_vtu(p, m);
    const ReadVtu r = read_vtu(p);
    EXPECT_EQ(r.file_attrs.at("type"), "UnstructuredGrid");
    EXPECT_EQ(r.file_attrs.at("version"), "1.0");
    EXPECT_EQ(r.file_attrs.at("byte_order"), "LittleEndian");
    EXPECT_EQ(r.file_attrs.at("header_type"), "UInt64");
    ASSERT_TRUE(r.has_appended);
    EXPECT_EQ(r.appended_attrs.at("encoding"), "raw");
    EXPECT_EQ(r.arrays.size(), 3u + 2u + 1u + 3u);
    for (const auto& a : r.arrays)
        EXPECT_EQ(a.attrs.at("format"), "appended");
    expect_round_trip(m, r);
    EXPECT_EQ(listing(), std::vector<std::string>{"mesh.vtu"});
}

TEST_F(VtkTest, AsciiRoundTripIsExact) {
    const VtkMesh m = mixed_mesh(false); // the text "nan" would drop a NaN's payload bits
    const fs::path p = dir_ / "mesh_ascii.vtu";
    write_vtu(p, m, VtkEncoding::ascii);
    const ReadVtu r = read_vtu(p);
    EXPECT_FALSE(r.has_appended);
    for (const auto& a : r.arrays)
        EXPECT_EQ(a.attrs.at("format"), "ascii");
    expect_round_trip(m, r);
}

TEST_F(VtkTest, PolyDataRoundTripKeepsTheSurface) {
    // A triangle and a quad sharing an edge (the membrane's facets and platen strips).
    VtkMesh m;
    m.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0.5), Vec3(0.5, 2, 1)};
    m.add_cell(vtk_triangle, {0, 1, 2});
    m.add_cell(vtk_quad, {1, 3, 4, 2});
    m.cell_data.push_back(scalar_array("strip", {0.0, 1.0}));
    m.point_data.push_back(scalar_array("id", {0, 1, 2, 3, 4}));
    const fs::path p = dir_ / "membrane_000000.vtp";
    write_vtp(p, m);
    const ReadVtu r = read_vtu(p);
    EXPECT_EQ(r.file_attrs.at("type"), "PolyData");
    EXPECT_EQ(r.piece_attrs.at("NumberOfPoints"), "5");
    EXPECT_EQ(r.piece_attrs.at("NumberOfPolys"), "2");
    EXPECT_TRUE(same_bits(r.values<double>("Points", "Points"), flatten(m.points)));
    EXPECT_TRUE(same_bits(r.values<std::int64_t>("Polys", "connectivity"), m.connectivity));
    EXPECT_TRUE(same_bits(r.values<std::int64_t>("Polys", "offsets"), m.offsets));
    EXPECT_THROW(r.get("Polys", "types"), std::exception) << "poly data has no types array";
    EXPECT_TRUE(same_bits(r.values<double>("CellData", "strip"), m.cell_data[0].values));
    // Only surface cells can be polygons of a PolyData.
    VtkMesh bad = m;
    bad.add_cell(vtk_line, {3, 4});
    bad.cell_data[0].values.push_back(0.0);
    EXPECT_THROW(write_vtp(dir_ / "bad.vtp", bad), std::invalid_argument);
    EXPECT_EQ(listing(), std::vector<std::string>{"membrane_000000.vtp"});
}

TEST_F(VtkTest, PointCloudHasOneVertexPerPoint) {
    const std::vector<Vec3> pts = {Vec3(1, 2, 3), Vec3(4, 5, 6), Vec3(-7, 8.5, 9)};
    VtkMesh m = point_cloud(pts);
    EXPECT_EQ(m.connectivity, (std::vector<std::int64_t>{0, 1, 2}));
    EXPECT_EQ(m.offsets, (std::vector<std::int64_t>{1, 2, 3}));
    EXPECT_EQ(m.types, (std::vector<std::uint8_t>{1, 1, 1}));
    m.point_data.push_back(scalar_array("id", {0, 1, 2}));
    const fs::path p = dir_ / "particles_0000001.vtu";
    write_vtu(p, m);
    expect_round_trip(m, read_vtu(p));
}

TEST_F(VtkTest, EmptyMeshIsValid) {
    const VtkMesh m = point_cloud({});
    const fs::path p = dir_ / "empty.vtu";
    write_vtu(p, m);
    const ReadVtu r = read_vtu(p);
    EXPECT_EQ(r.piece_attrs.at("NumberOfPoints"), "0");
    EXPECT_EQ(r.piece_attrs.at("NumberOfCells"), "0");
    expect_round_trip(m, r);
}

TEST_F(VtkTest, ValidationRejectsInconsistentMeshes) {
    const VtkMesh good = mixed_mesh(false);
    EXPECT_NO_THROW(validate(good));
    auto expect_bad = [&](auto mutate, const char* fragment) {
        VtkMesh m = good;
        mutate(m);
        try {
            validate(m);
            ADD_FAILURE() << "no error for: " << fragment;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    expect_bad([](VtkMesh& m) { m.offsets.pop_back(); }, "offsets");
    expect_bad([](VtkMesh& m) { m.offsets[1] = m.offsets[0]; }, "cell 1");
    expect_bad([](VtkMesh& m) { m.offsets.back() = 100; }, "connectivity size");
    expect_bad([](VtkMesh& m) { m.connectivity.push_back(0); }, "last offset");
    expect_bad([](VtkMesh& m) { m.connectivity[2] = 5; }, "point 5");
    expect_bad([](VtkMesh& m) { m.connectivity[2] = -1; }, "point -1");
    expect_bad([](VtkMesh& m) { m.types[1] = vtk_quad; }, "type 9 has 3 points");
    expect_bad([](VtkMesh& m) { m.types[4] = 0; }, "type 0");
    expect_bad([](VtkMesh& m) { m.point_data[0].values.pop_back(); }, "expected 1 x 5 = 5");
    expect_bad([](VtkMesh& m) { m.cell_data[0].values.push_back(1.0); }, "'saturation' has 6");
    expect_bad([](VtkMesh& m) { m.point_data[1].components = 0; }, "0 components");
    expect_bad([](VtkMesh& m) { m.cell_data[1].name = "saturation"; }, "appears twice");
    expect_bad([](VtkMesh& m) { m.point_data[0].name.clear(); }, "no name");
}

TEST_F(VtkTest, FailedWriteLeavesNoFileUnderTheFinalName) {
    VtkMesh bad = mixed_mesh(false);
    bad.connectivity[0] = 99;
    const fs::path p = dir_ / "mesh.vtu";
    EXPECT_THROW(write_vtu(p, bad), std::invalid_argument);
    EXPECT_FALSE(fs::exists(p));
    EXPECT_TRUE(listing().empty()); // no temporary left behind either

    // An earlier complete file stays as it was.
    const VtkMesh good = mixed_mesh(false);
    write_vtu(p, good);
    const std::string before = read_all(p);
    EXPECT_THROW(write_vtu(p, bad, VtkEncoding::ascii), std::invalid_argument);
    EXPECT_EQ(read_all(p), before);
    EXPECT_EQ(listing(), std::vector<std::string>{"mesh.vtu"});

    // An I/O failure is an InputError naming the file, and creates nothing.
    const fs::path missing = dir_ / "no_such_folder" / "mesh.vtu";
    try {
        write_vtu(missing, good);
        ADD_FAILURE() << "no error";
    } catch (const dempnm::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no_such_folder"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir_ / "no_such_folder"));
}

TEST_F(VtkTest, PvdListsEveryEntry) {
    const fs::path pvd = dir_ / "particles.pvd";
    PvdSeries series(pvd);
    EXPECT_FALSE(fs::exists(pvd)); // nothing written before the first entry
    const std::vector<double> times = {0.0, 1e-4, 0.1 + 0.2, 2.5e-3};
    const std::vector<std::string> files = {"particles/particles_0000000.vtu",
                                            "particles/particles_0001000.vtu",
                                            "particles/particles_0002000.vtu", "a&b \"c\".vtu"};
    for (std::size_t k = 0; k < times.size(); ++k) {
        series.add(times[k], fs::path(files[k]));
        EXPECT_EQ(series.size(), k + 1);
        const std::string s = read_all(pvd);
        std::vector<Tag> datasets;
        std::map<std::string, std::string> file_attrs;
        bool in_collection = false;
        for (std::size_t pos = s.find('<', s.find("?>")); pos != std::string::npos;) {
            const Tag t = parse_tag(s, pos);
            if (t.name == "VTKFile" && !t.closing)
                file_attrs = t.attrs;
            if (t.name == "Collection")
                in_collection = !t.closing;
            if (t.name == "DataSet") {
                EXPECT_TRUE(in_collection);
                EXPECT_TRUE(t.self_closing);
                datasets.push_back(t);
            }
            pos = s.find('<', t.end);
        }
        EXPECT_EQ(file_attrs.at("type"), "Collection");
        EXPECT_EQ(file_attrs.at("version"), "1.0");
        ASSERT_EQ(datasets.size(), k + 1);
        for (std::size_t i = 0; i <= k; ++i) {
            EXPECT_EQ(std::stod(datasets[i].attrs.at("timestep")), times[i]); // exact
            EXPECT_EQ(datasets[i].attrs.at("group"), "");
            EXPECT_EQ(datasets[i].attrs.at("part"), "0");
            EXPECT_EQ(datasets[i].attrs.at("file"), files[i]);
        }
    }
    EXPECT_EQ(listing(), std::vector<std::string>{"particles.pvd"});
}

TEST_F(VtkTest, PvdRejectsBadEntriesAndKeepsTheFile) {
    const fs::path pvd = dir_ / "pores.pvd";
    PvdSeries series(pvd);
    series.add(0.5, "pores/pores_0000000.vtu");
    const std::string before = read_all(pvd);
    EXPECT_THROW(series.add(std::numeric_limits<double>::quiet_NaN(), "x.vtu"),
                 std::invalid_argument);
    EXPECT_THROW(series.add(std::numeric_limits<double>::infinity(), "x.vtu"),
                 std::invalid_argument);
    EXPECT_THROW(series.add(1.0, dir_ / "absolute.vtu"), std::invalid_argument);
    EXPECT_THROW(series.add(1.0, ""), std::invalid_argument);
    EXPECT_EQ(series.size(), 1u);
    EXPECT_EQ(read_all(pvd), before);

    PvdSeries lost(dir_ / "missing" / "a.pvd");
    EXPECT_THROW(lost.add(0.0, "a.vtu"), dempnm::InputError);
    EXPECT_EQ(lost.size(), 0u);
    EXPECT_EQ(listing(), std::vector<std::string>{"pores.pvd"});
}
