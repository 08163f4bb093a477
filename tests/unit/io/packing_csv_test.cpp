// Packing CSV files: a bit-for-bit round trip, and an error naming file and line for every kind of
// bad input.
#include "dempnm/core/error.hpp"
#include "dempnm/core/rng.hpp"
#include "dempnm/io/packing_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace fs = std::filesystem;
using dempnm::Vec3;
using namespace dempnm::io;

namespace {

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

class PackingCsvTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("dempnm_packing_test_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    fs::path write(const std::string& text, const std::string& name = "packing.csv") {
        const fs::path p = dir_ / name;
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }
    /// Reading `text` must throw an InputError whose message starts with "<file>:<line>: " and
    /// contains `fragment`.
    void expect_error(const std::string& text, int line, const std::string& fragment) {
        const fs::path p = write(text);
        try {
            read_packing_csv(p);
            ADD_FAILURE() << "no error for:\n" << text;
        } catch (const dempnm::InputError& e) {
            const std::string msg = e.what();
            const std::string where = p.string() + ":" + std::to_string(line) + ": ";
            EXPECT_EQ(msg.rfind(where, 0), 0u) << msg;
            EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
        }
    }
    fs::path dir_;
};

} // namespace

TEST_F(PackingCsvTest, RoundTripIsBitExact) {
    dempnm::Rng rng(7);
    Packing p;
    p.extra_names = {"material", "id"};
    p.extra_values.resize(2);
    for (int i = 0; i < 200; ++i) {
        p.centres.emplace_back(rng.uniform(-1, 1), rng.uniform(-1e-6, 1e-6), rng.uniform() * 1e5);
        p.radii.push_back(rng.uniform(1e-4, 2e-3));
        p.extra_values[0].push_back(static_cast<double>(i % 3));
        p.extra_values[1].push_back(rng.uniform(-1e300, 1e300));
    }
    // Awkward values: denormal, largest double, negative zero, 0.1.
    p.centres.emplace_back(5e-324, 1.7976931348623157e308, -0.0);
    p.radii.push_back(0.1);
    p.extra_values[0].push_back(-0.0);
    p.extra_values[1].push_back(2.2250738585072014e-308);

    const fs::path path = dir_ / "out.csv";
    write_packing_csv(path, p);
    const Packing q = read_packing_csv(path);
    ASSERT_EQ(q.size(), p.size());
    EXPECT_EQ(q.extra_names, p.extra_names);
    ASSERT_EQ(q.extra_values.size(), 2u);
    for (std::size_t i = 0; i < p.size(); ++i) {
        for (int k = 0; k < 3; ++k)
            EXPECT_TRUE(same_bits(q.centres[i][k], p.centres[i][k])) << i;
        EXPECT_TRUE(same_bits(q.radii[i], p.radii[i])) << i;
        for (std::size_t c = 0; c < 2; ++c)
            EXPECT_TRUE(same_bits(q.extra_values[c][i], p.extra_values[c][i])) << i;
    }
    // Only the final file: the temporary was renamed.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(PackingCsvTest, ToleratesBlankLinesSpacesCrLfAndPlusSigns) {
    const Packing p =
        read_packing_csv(write("\n x , y , z , r \r\n1, 2 ,3,0.5\r\n\n  \n+4,-5,6e-1,+1E-3\n"));
    ASSERT_EQ(p.size(), 2u);
    EXPECT_EQ(p.centres[0], Vec3(1, 2, 3));
    EXPECT_EQ(p.radii[0], 0.5);
    EXPECT_EQ(p.centres[1], Vec3(4, -5, 0.6));
    EXPECT_EQ(p.radii[1], 1e-3);
    EXPECT_TRUE(p.extra_names.empty());
}

TEST_F(PackingCsvTest, WrongHeader) {
    expect_error("a,b,c,d\n1,2,3,4\n", 1, "expected it to start with 'x,y,z,r'");
    expect_error("\n\nx,y,z\n1,2,3\n", 3, "header is 'x,y,z'");
    expect_error("1,2,3,0.5\n", 1, "header");
}

TEST_F(PackingCsvTest, MalformedLine) {
    expect_error("x,y,z,r\n1,2,3,0.5\n1,2,abc,0.5\n", 3, "column 'z' is 'abc', expected a number");
    expect_error("x,y,z,r\n1,2,3,0.5x\n", 2, "column 'r'");
    expect_error("x,y,z,r\n1,,3,0.5\n", 2, "column 'y' is ''");
    expect_error("x,y,z,r\n1,2,++3,0.5\n", 2, "column 'z'");
}

TEST_F(PackingCsvTest, WrongColumnCount) {
    expect_error("x,y,z,r\n1,2,3\n", 2, "found 3 values, expected 4");
    expect_error("x,y,z,r,id\n1,2,3,0.5,1\n1,2,3,0.5\n", 3, "found 4 values, expected 5");
    expect_error("x,y,z,r\n1,2,3,0.5,\n", 2, "found 5 values, expected 4");
}

TEST_F(PackingCsvTest, NonPositiveRadius) {
    expect_error("x,y,z,r\n0,0,0,0\n", 2, "radius is 0, expected a positive number");
    expect_error("x,y,z,r\n0,0,0,1\n0,0,0,-1e-3\n", 3, "radius is -1e-3");
}

TEST_F(PackingCsvTest, NonFiniteValues) {
    expect_error("x,y,z,r\nnan,0,0,1\n", 2, "column 'x' is 'nan', expected a finite number");
    expect_error("x,y,z,r\n0,inf,0,1\n", 2, "column 'y' is 'inf'");
    expect_error("x,y,z,r\n0,0,-infinity,1\n", 2, "column 'z'");
    expect_error("x,y,z,r\n0,0,0,nan\n", 2, "column 'r'");
    expect_error("x,y,z,r,id\n0,0,0,1,inf\n", 2, "column 'id'");
}

TEST_F(PackingCsvTest, EmptyFile) {
    expect_error("", 1, "empty");
    expect_error("\n  \n\n", 3, "empty");
    expect_error("x,y,z,r\n\n", 2, "no spheres");
}

TEST_F(PackingCsvTest, MissingFileNamesIt) {
    const fs::path p = dir_ / "nope.csv";
    try {
        read_packing_csv(p);
        ADD_FAILURE() << "no error";
    } catch (const dempnm::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
}

TEST_F(PackingCsvTest, WriterRejectsInconsistentColumns) {
    Packing p;
    p.centres = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
    p.radii = {0.5, 0.5};
    p.extra_names = {"id"};
    p.extra_values = {{1.0}};
    const fs::path path = dir_ / "bad.csv";
    EXPECT_THROW(write_packing_csv(path, p), std::invalid_argument);
    p.extra_values = {};
    EXPECT_THROW(write_packing_csv(path, p), std::invalid_argument);
    p.extra_names.clear();
    p.radii.pop_back();
    EXPECT_THROW(write_packing_csv(path, p), std::invalid_argument);
    EXPECT_FALSE(fs::exists(path));
}
