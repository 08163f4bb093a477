// io/vtu_read reads back what io/vtk writes, in both encodings, and names the file and the fault
// when a snapshot is not one of ours.
#include "dempnm/core/error.hpp"
#include "dempnm/io/vtk.hpp"
#include "dempnm/io/vtu_read.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace dempnm::io {
namespace {

namespace fs = std::filesystem;

TEST(VtuRead, ReadsBackPointsAndArraysInBothEncodings) {
    const fs::path dir = fs::temp_directory_path() / "dempnm_vtu_read_test";
    fs::create_directories(dir);
    VtkMesh m = point_cloud({Vec3(1, 2, 3), Vec3(-4, 5.5, 1e-7)});
    m.point_data.push_back(scalar_array("radius", {0.5, 0.25}));
    m.point_data.push_back(vector_array("velocity", {Vec3(1, 0, 0), Vec3(0, -1, 2)}));
    for (VtkEncoding enc : {VtkEncoding::raw, VtkEncoding::ascii}) {
        write_vtu(dir / "p.vtu", m, enc);
        const VtuPoints r = read_vtu_points(dir / "p.vtu");
        ASSERT_EQ(r.points.size(), 2u);
        EXPECT_EQ(r.points[1], Vec3(-4, 5.5, 1e-7));
        EXPECT_EQ(r.array("radius"), (std::vector<double>{0.5, 0.25}));
        EXPECT_EQ(r.array("velocity", 3)[5], 2.0);
        EXPECT_THROW(r.array("velocity", 1), InputError);
        try {
            r.array("id");
            FAIL() << "expected an InputError";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("p.vtu"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("'id'"), std::string::npos) << e.what();
        }
    }
    std::ofstream(dir / "bad.vtu") << "<VTKFile type=\"PolyData\"></VTKFile>";
    EXPECT_THROW(read_vtu_points(dir / "bad.vtu"), InputError);
    EXPECT_THROW(read_vtu_points(dir / "missing.vtu"), InputError);
    fs::remove_all(dir);
}

TEST(VtuRead, ReadsAPvdSeries) {
    const fs::path dir = fs::temp_directory_path() / "dempnm_pvd_read_test";
    fs::create_directories(dir);
    PvdSeries s(dir / "particles.pvd");
    s.add(0.0, "vtk/a.vtu");
    s.add(0.02, "vtk/b.vtu");
    const auto e = read_pvd(dir / "particles.pvd");
    ASSERT_EQ(e.size(), 2u);
    EXPECT_DOUBLE_EQ(e[1].time, 0.02);
    EXPECT_EQ(e[1].file, dir / "vtk/b.vtu");
    fs::remove_all(dir);
}

} // namespace
} // namespace dempnm::io
