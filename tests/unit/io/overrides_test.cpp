// `--set key=value` (ParamSet::set_from_text) and number_list parameters (core/parameters,
// io/config): each kind typed by the schema, errors naming the option, the key, the value and what
// was expected; lists from a TOML array, from the comma string of older case files and from
// --set; to_toml() writes a list that reads back to the same values.
#include "dempnm/core/error.hpp"
#include "dempnm/core/parameters.hpp"
#include "dempnm/io/config.hpp"

#include <gtest/gtest.h>

using namespace dempnm;

namespace {

ParamSet make() {
    return ParamSet(
        {number_param("contact.friction", "-", 0.5, 0.0, 2.0, "friction"),
         integer_param("run.steps", 10, 1, 100, "steps"), bool_param("run.quiet", false, "quiet"),
         text_param("run.mode", "a", {"a", "b"}, "mode"),
         number_list_param("path.suctions", "Pa", {1.0, 2.0}, 0.0, 1e6, 1, 4, "suctions")});
}

std::string error_of(const std::string& key, const std::string& value) {
    ParamSet p = make();
    try {
        p.set_from_text(key, value, "--set " + key + "=" + value);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(Overrides, EveryKindFromText) {
    ParamSet p = make();
    p.set_from_text("contact.friction", "0.25", "--set");
    p.set_from_text("run.steps", "7", "--set");
    p.set_from_text("run.quiet", "true", "--set");
    p.set_from_text("run.mode", "b", "--set");
    p.set_from_text("path.suctions", "0,10e3, 2e4", "--set");
    EXPECT_EQ(p.number("contact.friction"), 0.25);
    EXPECT_EQ(p.integer("run.steps"), 7);
    EXPECT_TRUE(p.flag("run.quiet"));
    EXPECT_EQ(p.text("run.mode"), "b");
    EXPECT_EQ(p.numbers("path.suctions"), (std::vector<double>{0.0, 1e4, 2e4}));
    EXPECT_TRUE(p.is_set("path.suctions"));
    p.set_from_text("path.suctions", "[5, 6]", "--set");
    EXPECT_EQ(p.numbers("path.suctions"), (std::vector<double>{5.0, 6.0}));
}

TEST(Overrides, ErrorsNameKeyValueAndExpectation) {
    auto has = [](const std::string& msg, std::initializer_list<const char*> parts) {
        EXPECT_FALSE(msg.empty());
        for (const char* s : parts)
            EXPECT_NE(msg.find(s), std::string::npos) << msg;
    };
    has(error_of("contact.friction", "abc"),
        {"--set contact.friction=abc", "'abc'", "a number in"});
    has(error_of("contact.friction", "3"), {"contact.friction", "out of range", "[0.0, 2.0]"});
    has(error_of("run.steps", "2.5"), {"run.steps", "not an integer", "[1, 100]"});
    has(error_of("run.quiet", "yes"), {"run.quiet", "'yes'", "true or false"});
    has(error_of("run.mode", "c"), {"run.mode", "\"c\"", "one of \"a\", \"b\""});
    has(error_of("path.suctions", "1,-2"), {"path.suctions", "-2", "out of range"});
    has(error_of("path.suctions", "1,x"), {"path.suctions", "'x'", "not a number"});
    has(error_of("path.suctions", "1,2,3,4,5"), {"path.suctions", "5 entries", "1 to 4"});
    has(error_of("contact.frict", "1"), {"unknown parameter 'contact.frict'", "contact.friction"});
}

TEST(Overrides, NumberListInCaseFiles) {
    ParamSet p = make();
    io::read_case_text("[path]\nsuctions = [0, 1.5e3]\n", "case.toml", p);
    EXPECT_EQ(p.numbers("path.suctions"), (std::vector<double>{0.0, 1.5e3}));
    ParamSet old = make(); // the comma string of older case files
    io::read_case_text("[path]\nsuctions = \"3e3,4e3\"\n", "case.toml", old);
    EXPECT_EQ(old.numbers("path.suctions"), (std::vector<double>{3e3, 4e3}));
    ParamSet bad = make();
    EXPECT_THROW(io::read_case_text("[path]\nsuctions = [1, \"a\"]\n", "case.toml", bad),
                 InputError);
    EXPECT_THROW(io::read_case_text("[path]\nsuctions = 3\n", "case.toml", bad), InputError);
    // Round trip through to_toml.
    ParamSet back = make();
    io::read_case_text(p.to_toml(), "printed.toml", back);
    EXPECT_EQ(back.numbers("path.suctions"), p.numbers("path.suctions"));
}

TEST(Overrides, SharedKeysAreOneParameter) {
    const auto joined = join_schemas(
        {{number_param("a.x", "-", 1, 0, 2, "x")},
         {number_param("a.x", "-", 1, 0, 2, "x"), number_param("a.y", "-", 1, 0, 2, "y")}});
    EXPECT_EQ(joined.size(), 2u);
}
