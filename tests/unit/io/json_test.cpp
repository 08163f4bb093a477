// The JSON writer: string escaping, numbers that read back exactly, object layout.
#include "dempnm/io/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

using namespace dempnm::io;

TEST(Json, StringEscaping) {
    EXPECT_EQ(json_string(""), "\"\"");
    EXPECT_EQ(json_string("plain"), "\"plain\"");
    EXPECT_EQ(json_string("a\"b"), "\"a\\\"b\"");
    EXPECT_EQ(json_string("C:\\tmp"), "\"C:\\\\tmp\"");
    EXPECT_EQ(json_string("l1\nl2\tx"), "\"l1\\nl2\\tx\"");
    EXPECT_EQ(json_string(std::string("\x01\x1f\r\b", 4)), "\"\\u0001\\u001f\\u000d\\u0008\"");
    EXPECT_EQ(json_string(std::string("nul\0end", 7)), "\"nul\\u0000end\"");
    // UTF-8 and '/' pass through unchanged.
    EXPECT_EQ(json_string("σ₁ = 10 kPa / m"), "\"σ₁ = 10 kPa / m\"");
}

TEST(Json, NumbersReadBackExactly) {
    const double values[] = {0.0,
                             -0.0,
                             0.1,
                             0.1 + 0.2,
                             1.0 / 3.0,
                             -2.5e-7,
                             5e-324,
                             2.2250738585072014e-308,
                             1.7976931348623157e308,
                             123456789012345678.0,
                             3.141592653589793};
    for (double v : values) {
        const std::string s = json_number(v);
        const double back = std::strtod(s.c_str(), nullptr);
        EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << s;
    }
    EXPECT_EQ(json_number(std::numeric_limits<double>::quiet_NaN()), "null");
    EXPECT_EQ(json_number(std::numeric_limits<double>::infinity()), "null");
    EXPECT_EQ(json_number(-std::numeric_limits<double>::infinity()), "null");
    EXPECT_EQ(json_number(2.0), "2");
}

TEST(Json, ObjectLineAndPretty) {
    JsonObject inner;
    inner.add("p_Pa", 1.5e5).add("ok", true);
    JsonObject o;
    o.add("name", "tiny \"triaxial\"")
        .add("steps", 1000)
        .add("particles", std::size_t{64})
        .add("big", std::int64_t{-9007199254740993})
        .add("quiet", false)
        .add("stage", inner)
        .add("curve", std::vector<double>{0.5, 1.0, std::nan("")})
        .add("empty", std::vector<double>{});
    EXPECT_EQ(o.line(), "{\"name\":\"tiny \\\"triaxial\\\"\",\"steps\":1000,\"particles\":64,"
                        "\"big\":-9007199254740993,\"quiet\":false,"
                        "\"stage\":{\"p_Pa\":150000,\"ok\":true},\"curve\":[0.5,1,null],"
                        "\"empty\":[]}");
    EXPECT_EQ(o.pretty(), "{\n"
                          "  \"name\": \"tiny \\\"triaxial\\\"\",\n"
                          "  \"steps\": 1000,\n"
                          "  \"particles\": 64,\n"
                          "  \"big\": -9007199254740993,\n"
                          "  \"quiet\": false,\n"
                          "  \"stage\": {\n"
                          "    \"p_Pa\": 150000,\n"
                          "    \"ok\": true\n"
                          "  },\n"
                          "  \"curve\": [0.5,1,null],\n"
                          "  \"empty\": []\n"
                          "}");
    EXPECT_EQ(JsonObject().line(), "{}");
    // A nested object is copied when added: later changes to it do not show.
    inner.add("late", 1);
    EXPECT_EQ(o.line().find("late"), std::string::npos);
}
