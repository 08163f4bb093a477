// The CSV reader of the tables dempnm reads back (io/csv_read.hpp): cells, numbers, columns by
// header name, the last row of a table still being written.
#include "dempnm/core/error.hpp"
#include "dempnm/io/csv_read.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace dempnm::io;

namespace {

fs::path write_file(const std::string& name, const std::string& text) {
    const fs::path p =
        fs::temp_directory_path() / ("dempnm_csv_read_" + std::to_string(::getpid()) + "_" + name);
    std::ofstream(p) << text;
    return p;
}

TEST(CsvReadTest, SplitsEveryCommaAndDropsCarriageReturns) {
    EXPECT_EQ(split_csv_line("a,,b\r"), (std::vector<std::string>{"a", "", "b"}));
    EXPECT_EQ(split_csv_line(""), (std::vector<std::string>{""}));
    EXPECT_EQ(split_csv_line("x,"), (std::vector<std::string>{"x", ""}));
}

TEST(CsvReadTest, NumbersAndNaN) {
    EXPECT_EQ(csv_number("1.5e3"), 1500.0);
    EXPECT_TRUE(std::isnan(csv_number("")));
    EXPECT_TRUE(std::isnan(csv_number("abc")));
}

TEST(CsvReadTest, ColumnsByHeaderName) {
    const fs::path p = write_file("cols.csv", "a,b,name\n1,2,x\n\n3,,y\n4\n");
    auto cols = read_csv_columns(p);
    ASSERT_EQ(cols.size(), 3u);
    EXPECT_EQ(cols["a"], (std::vector<double>{1, 3, 4}));
    ASSERT_EQ(cols["b"].size(), 3u);
    EXPECT_EQ(cols["b"][0], 2.0);
    EXPECT_TRUE(std::isnan(cols["b"][1])); // empty cell
    EXPECT_TRUE(std::isnan(cols["b"][2])); // short row
    EXPECT_TRUE(std::isnan(cols["name"][0]));
    fs::remove(p);
}

TEST(CsvReadTest, MissingOrEmptyFileNamesIt) {
    EXPECT_THROW(read_csv_columns("/nonexistent/dempnm.csv"), dempnm::InputError);
    const fs::path p = write_file("empty.csv", "");
    try {
        read_csv_columns(p);
        FAIL() << "no error for an empty file";
    } catch (const dempnm::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos);
    }
    fs::remove(p);
}

TEST(CsvReadTest, LastRowOfATableBeingWritten) {
    const fs::path p = write_file("last.csv", "step,axial_strain\n1,0.1\n2,0.2\n\n");
    const auto [header, row] = read_csv_last_row(p);
    EXPECT_EQ(header, (std::vector<std::string>{"step", "axial_strain"}));
    EXPECT_EQ(row, (std::vector<std::string>{"2", "0.2"}));
    fs::remove(p);
    EXPECT_TRUE(read_csv_last_row(p).first.empty()); // gone: nothing
    const fs::path h = write_file("header_only.csv", "step,axial_strain\n");
    EXPECT_TRUE(read_csv_last_row(h).second.empty());
    fs::remove(h);
}

} // namespace
