#pragma once
// Parameter schemas: the single source of truth for every user-settable parameter. Each layer
// declares its parameters as a list of ParamSpec (name, unit, default, allowed range, one-line doc);
// the TOML reader (io/config), `dempnm print-defaults`, the validation errors and the docs all read it.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace dempnm {

/// number_list: a list of numbers, each in [min, max], e.g. the suctions of a path. In a case file
/// it is a TOML array (`[0.0, 10e3]`); a string of numbers separated by commas or spaces (the form
/// of older case files) and `--set key=1,2,3` are read too.
enum class ParamKind { number, integer, boolean, text, number_list };

struct ParamSpec {
    std::string key;  ///< dotted "section.name", e.g. "contact.friction"
    ParamKind kind;   ///< value type
    std::string unit; ///< SI unit, "-" when dimensionless
    double default_number = 0.0; ///< default (number, integer, boolean as 0/1)
    double min = 0.0;            ///< allowed range, inclusive (number, integer)
    double max = 0.0;
    std::string doc;                  ///< one line
    std::string default_text{};       ///< default (text)
    std::vector<std::string> choices{}; ///< allowed values (text); empty = any
    std::vector<double> default_list{}; ///< default (number_list)
    std::size_t min_count = 0;          ///< number_list: fewest entries
    std::size_t max_count = 0;          ///< number_list: most entries (0: no limit)
};

inline ParamSpec number_param(std::string key, std::string unit, double def, double min, double max,
                              std::string doc) {
    return {std::move(key), ParamKind::number, std::move(unit), def, min, max, std::move(doc)};
}
inline ParamSpec integer_param(std::string key, std::int64_t def, std::int64_t min,
                               std::int64_t max, std::string doc) {
    return {std::move(key), ParamKind::integer, "-", static_cast<double>(def),
            static_cast<double>(min), static_cast<double>(max), std::move(doc)};
}
inline ParamSpec bool_param(std::string key, bool def, std::string doc) {
    return {std::move(key), ParamKind::boolean, "-", def ? 1.0 : 0.0, 0.0, 1.0, std::move(doc)};
}
inline ParamSpec text_param(std::string key, std::string def, std::vector<std::string> choices,
                            std::string doc) {
    return {std::move(key), ParamKind::text, "-", 0.0,       0.0, 0.0, std::move(doc),
            std::move(def), std::move(choices)};
}

/// A list of numbers, each in [min, max] (`unit`), with between min_count and max_count entries
/// (max_count 0: any number).
inline ParamSpec number_list_param(std::string key, std::string unit, std::vector<double> def,
                                   double min, double max, std::size_t min_count,
                                   std::size_t max_count, std::string doc) {
    ParamSpec s{std::move(key), ParamKind::number_list, std::move(unit), 0.0, min, max,
                std::move(doc)};
    s.default_list = std::move(def);
    s.min_count = min_count;
    s.max_count = max_count;
    return s;
}

/// Numbers separated by commas or spaces, optionally inside [ ]; `where` and `key` name the
/// source in errors. Empty text gives an empty list.
std::vector<double> parse_number_list(const std::string& text, const std::string& where,
                                      const std::string& key);

/// Values for one schema. Starts at the defaults; set() checks type and range and throws InputError
/// naming `where` (e.g. "case.toml:12" or "--particles"), the key, the value and the allowed range.
class ParamSet {
  public:
    explicit ParamSet(std::vector<ParamSpec> schema);

    const std::vector<ParamSpec>& schema() const { return schema_; }
    const ParamSpec* find(const std::string& key) const;
    bool has(const std::string& key) const { return find(key) != nullptr; }

    double number(const std::string& key) const;
    std::int64_t integer(const std::string& key) const;
    bool flag(const std::string& key) const;
    const std::string& text(const std::string& key) const;
    const std::vector<double>& numbers(const std::string& key) const;
    /// Whether the user set this key (file or command line) rather than leaving the default.
    bool is_set(const std::string& key) const;

    void set_number(const std::string& key, double v, const std::string& where);
    void set_integer(const std::string& key, std::int64_t v, const std::string& where);
    void set_flag(const std::string& key, bool v, const std::string& where);
    void set_text(const std::string& key, const std::string& v, const std::string& where);
    void set_numbers(const std::string& key, const std::vector<double>& v, const std::string& where);
    /// Set a key from its text form, typed by the schema: a number, an integer, true/false, a
    /// string (as is) or a list of numbers; used by `--set key=value`. Errors name `where`, the
    /// key, the value and the expected type and range.
    void set_from_text(const std::string& key, const std::string& value, const std::string& where);
    /// Copy the value of `from_key` in `from` (same kind) into `key` here.
    void copy_from(const ParamSet& from, const std::string& from_key, const std::string& key,
                   const std::string& where);
    /// The value of `key` as TOML text (`0.5`, `12`, `true`, `"msp"`, `[0.0, 10000.0]`).
    std::string value_toml(const std::string& key) const;

    /// The whole set as a valid TOML case file, each key with its unit, range and doc as a comment.
    std::string to_toml() const;
    /// "allowed range [a, b]" or "one of a, b, c" for error messages.
    static std::string allowed(const ParamSpec& spec);

  private:
    const ParamSpec& spec(const std::string& key) const;
    std::vector<ParamSpec> schema_;
    std::map<std::string, double> numbers_;
    std::map<std::string, std::string> texts_;
    std::map<std::string, std::vector<double>> lists_;
    std::map<std::string, bool> set_;
};

/// Concatenate schemas (each layer contributes its own list); a key that appears twice is one
/// parameter shared by those layers, kept at its first declaration.
std::vector<ParamSpec> join_schemas(std::initializer_list<std::vector<ParamSpec>> parts);

} // namespace dempnm
