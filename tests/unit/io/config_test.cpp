// TOML case files against a parameter schema (io/config + core/parameters): every error names
// file:line and the key; to_toml() reads back to the same values.
#include "dempnm/core/error.hpp"
#include "dempnm/core/parameters.hpp"
#include "dempnm/io/config.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace dempnm;

namespace {

std::vector<ParamSpec> test_schema() {
    const auto int64_max = std::numeric_limits<std::int64_t>::max();
    // Sections interleaved on purpose (as join_schemas of several layers can give), a top-level key
    // after sectioned ones, and a nested section.
    return join_schemas({
        {number_param("contact.friction", "-", 0.5, 0.0, 2.0, "sliding friction coefficient"),
         number_param("contact.young", "Pa", 1e8, 1e3, 1e12, "Young's modulus"),
         integer_param("run.steps", 1000, 1, 1000000000, "number of steps"),
         bool_param("run.quiet", false, "no progress output")},
        {text_param("run.mode", "triaxial", {"triaxial", "oedometer"}, "test type"),
         number_param("contact.restitution", "-", 0.3, 0.0, 1.0, "restitution coefficient"),
         text_param("output.name", "run", {}, "run name"),
         number_param("dem.contact.damping", "-", 0.05, 0.0, 1.0, "local damping"),
         integer_param("seed", 42, 0, int64_max, "random seed")},
    });
}

/// read_case_text must throw an InputError starting with "case.toml:<line>: " and containing every
/// fragment.
void expect_error(const std::string& text, int line, std::initializer_list<std::string> fragments) {
    ParamSet p(test_schema());
    try {
        io::read_case_text(text, "case.toml", p);
        ADD_FAILURE() << "no error for:\n" << text;
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.rfind("case.toml:" + std::to_string(line) + ": ", 0), 0u) << msg;
        for (const auto& f : fragments)
            EXPECT_NE(msg.find(f), std::string::npos) << msg;
    }
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_same_values(const ParamSet& a, const ParamSet& b) {
    for (const auto& s : a.schema()) {
        SCOPED_TRACE(s.key);
        switch (s.kind) {
        case ParamKind::number:
            EXPECT_TRUE(same_bits(a.number(s.key), b.number(s.key)));
            break;
        case ParamKind::integer:
            EXPECT_EQ(a.integer(s.key), b.integer(s.key));
            break;
        case ParamKind::boolean:
            EXPECT_EQ(a.flag(s.key), b.flag(s.key));
            break;
        case ParamKind::text:
            EXPECT_EQ(a.text(s.key), b.text(s.key));
            break;
        case ParamKind::number_list:
            EXPECT_EQ(a.numbers(s.key), b.numbers(s.key));
            break;
        }
    }
}

} // namespace

TEST(Config, DefaultsAndValues) {
    ParamSet p(test_schema());
    EXPECT_EQ(p.number("contact.friction"), 0.5);
    EXPECT_EQ(p.integer("run.steps"), 1000);
    EXPECT_FALSE(p.flag("run.quiet"));
    EXPECT_EQ(p.text("run.mode"), "triaxial");
    EXPECT_FALSE(p.is_set("contact.friction"));
    io::read_case_text("seed = 7\n"
                       "[contact]\n"
                       "friction = 0.35\n"
                       "young = 200000  # an integer is fine for a number\n"
                       "[run]\n"
                       "steps = 5000\n"
                       "quiet = true\n"
                       "mode = \"oedometer\"\n",
                       "case.toml", p);
    EXPECT_EQ(p.number("contact.friction"), 0.35);
    EXPECT_EQ(p.number("contact.young"), 200000.0);
    EXPECT_EQ(p.integer("run.steps"), 5000);
    EXPECT_TRUE(p.flag("run.quiet"));
    EXPECT_EQ(p.text("run.mode"), "oedometer");
    EXPECT_EQ(p.integer("seed"), 7);
    EXPECT_TRUE(p.is_set("contact.friction"));
    EXPECT_FALSE(p.is_set("contact.restitution"));
    EXPECT_THROW(p.number("contact.nothing"), std::logic_error);
}

TEST(Config, NestedTablesDottedKeysAndInlineTables) {
    ParamSet p(test_schema());
    io::read_case_text("[dem.contact]\ndamping = 0.2\n", "case.toml", p);
    EXPECT_EQ(p.number("dem.contact.damping"), 0.2);
    io::read_case_text("[dem]\ncontact.damping = 0.3\n", "case.toml", p);
    EXPECT_EQ(p.number("dem.contact.damping"), 0.3);
    io::read_case_text("dem = { contact = { damping = 0.4 } }\n", "case.toml", p);
    EXPECT_EQ(p.number("dem.contact.damping"), 0.4);
    expect_error("[dem.contact]\ndamping = 0.2\nstiffness = 3.0\n", 3,
                 {"unknown key 'dem.contact.stiffness'", "dem.contact.damping"});
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
    expect_error("[contact]\nfriction = 0.3\nfrcition = 0.3\n", 3,
                 {"unknown key 'contact.frcition'", "contact.friction"});
    expect_error("# a comment\n\nnot_a_key = 1\n", 3, {"unknown key 'not_a_key'"});
    expect_error("[nosuch]\nx = 1\n", 2, {"unknown key 'nosuch.x'"});
}

TEST(Config, OutOfRangeNamesTheAllowedRange) {
    expect_error("[contact]\nfriction = 2.5\n", 2,
                 {"'contact.friction'", "2.5", "out of range", "[0.0, 2.0]"});
    expect_error("[contact]\nyoung = 1e13\n", 2, {"'contact.young'", "[1000.0, 1e+12] Pa"});
    expect_error("[contact]\nfriction = nan\n", 2, {"'contact.friction'", "out of range"});
    expect_error("[contact]\nfriction = -inf\n", 2, {"out of range"});
    expect_error("[run]\nsteps = 0\n", 2,
                 {"'run.steps'", "out of range", "an integer in [1, 1000000000]"});
    expect_error("seed = -1\n", 1, {"'seed'", "[0, 9223372036854775807]"});
    expect_error("[run]\nmode = \"shear\"\n", 2,
                 {"'run.mode'", "\"shear\"", "one of \"triaxial\", \"oedometer\""});
}

TEST(Config, WrongTypeNamesTheExpectedType) {
    expect_error("[contact]\nfriction = \"high\"\n", 2, {"'contact.friction'", "must be a number"});
    expect_error("[run]\nsteps = 10.5\n", 2, {"'run.steps'", "must be an integer"});
    expect_error("[run]\nquiet = 1\n", 2, {"'run.quiet'", "must be true or false"});
    expect_error("[run]\nmode = 3\n", 2, {"'run.mode'", "must be a string"});
    expect_error("[contact]\nfriction = [0.1, 0.2]\n", 2,
                 {"'contact.friction'", "must be a number"});
}

TEST(Config, SyntaxErrorNamesFileAndLine) {
    expect_error("[contact]\nfriction = = 0.3\n", 2, {});
    expect_error("[contact]\nfriction = 0.3\nfriction = 0.4\n", 3, {});
}

TEST(Config, ReadCaseFileNamesTheFile) {
    const fs::path dir =
        fs::temp_directory_path() / ("dempnm_config_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path file = dir / "case.toml";
    std::ofstream(file) << "[contact]\nfriction = 0.3\n\nbad = 1\n";
    ParamSet p(test_schema());
    try {
        io::read_case_file(file, p);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(file.string() + ":4: ", 0), 0u) << e.what();
    }
    EXPECT_THROW(io::read_case_file(dir / "missing.toml", p), InputError);
    EXPECT_THROW(io::read_case_file(dir, p), InputError); // a folder is not a case file
    fs::remove_all(dir);
}

TEST(Parameters, SettersCheckTypeAndRange) {
    ParamSet p(test_schema());
    p.set_number("run.steps", 10.0, "--steps"); // a whole number is an integer
    EXPECT_EQ(p.integer("run.steps"), 10);
    p.set_integer("contact.friction", 1, "--friction"); // an integer is a number
    EXPECT_EQ(p.number("contact.friction"), 1.0);
    // Huge or infinite values for an integer key are range errors (not an undefined cast).
    EXPECT_THROW(p.set_number("run.steps", std::numeric_limits<double>::infinity(), "--steps"),
                 InputError);
    EXPECT_THROW(p.set_number("run.steps", 1e30, "--steps"), InputError);
    EXPECT_THROW(p.set_number("run.steps", 2.5, "--steps"), InputError);
    EXPECT_THROW(p.set_number("run.quiet", 1.0, "--quiet"), InputError);
    EXPECT_THROW(p.set_text("run.steps", "x", "--steps"), InputError);
    EXPECT_THROW(p.set_flag("run.mode", true, "--mode"), InputError);
    try {
        p.set_number("contact.nope", 1.0, "--particles");
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "--particles: unknown parameter 'contact.nope'");
    }
    EXPECT_EQ(p.integer("run.steps"), 10); // failed sets change nothing
}

TEST(Parameters, AllowedTexts) {
    const auto s = test_schema();
    auto find = [&](const std::string& key) {
        for (const auto& x : s)
            if (x.key == key)
                return x;
        throw std::logic_error(key);
    };
    EXPECT_EQ(ParamSet::allowed(find("contact.friction")), "a number in [0.0, 2.0] -");
    EXPECT_EQ(ParamSet::allowed(find("contact.young")), "a number in [1000.0, 1e+12] Pa");
    EXPECT_EQ(ParamSet::allowed(find("run.steps")), "an integer in [1, 1000000000]");
    EXPECT_EQ(ParamSet::allowed(find("seed")), "an integer in [0, 9223372036854775807]");
    EXPECT_EQ(ParamSet::allowed(find("run.quiet")), "true or false");
    EXPECT_EQ(ParamSet::allowed(find("run.mode")), "one of \"triaxial\", \"oedometer\"");
    EXPECT_EQ(ParamSet::allowed(find("output.name")), "a string");
    EXPECT_EQ(ParamSet::allowed(integer_param("big", 0, -5, 1000000000000, "")),
              "an integer in [-5, 1000000000000]");
}

TEST(Parameters, ToTomlReadsBackToTheSameValues) {
    // Defaults.
    {
        const ParamSet a(test_schema());
        ParamSet b(test_schema());
        io::read_case_text(a.to_toml(), "defaults.toml", b);
        expect_same_values(a, b);
    }
    // Values that need every digit, and a string that needs escaping.
    ParamSet a(test_schema());
    a.set_number("contact.friction", 0.1 + 0.2, "test");
    a.set_number("contact.young", 123456789.01234567, "test");
    a.set_number("contact.restitution", 5e-324, "test");
    a.set_number("dem.contact.damping", 1.0 / 3.0, "test");
    a.set_integer("run.steps", 999999999, "test");
    a.set_flag("run.quiet", true, "test");
    a.set_text("run.mode", "oedometer", "test");
    a.set_text("output.name", "say \"hi\" C:\\tmp\ttab", "test");
    a.set_integer("seed", std::numeric_limits<std::int64_t>::max() / 1024, "test");
    const std::string toml = a.to_toml();
    ParamSet b(test_schema());
    io::read_case_text(toml, "generated.toml", b);
    expect_same_values(a, b);
    EXPECT_EQ(b.to_toml(), toml);
    // One [table] per section, top-level keys before any table.
    EXPECT_EQ(toml.find("[contact]"), toml.rfind("[contact]"));
    EXPECT_LT(toml.find("seed = "), toml.find("\n["));
}
