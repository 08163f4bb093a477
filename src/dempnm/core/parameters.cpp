#include "dempnm/core/parameters.hpp"

#include "dempnm/core/error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace dempnm {
namespace {

/// Shortest text that reads back to the same double, as a TOML float (with '.' or an exponent).
std::string fmt_number(double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, res.ptr);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0"; // "n": inf, nan
    return s;
}

/// An integer bound (held as a double), without the ".0"; clamped to the int64 range.
std::string fmt_integer(double v) {
    if (std::isnan(v)) return "nan";
    if (v >= 0x1p63) return std::to_string(std::numeric_limits<std::int64_t>::max());
    if (v < -0x1p63) return std::to_string(std::numeric_limits<std::int64_t>::min());
    return std::to_string(static_cast<std::int64_t>(v));
}

/// A TOML basic string.
std::string toml_string(const std::string& v) {
    std::string out = "\"";
    for (char c : v) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
            out += buf;
        } else {
            out += c;
        }
    }
    return out + '"';
}

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string::npos) return {};
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::string fmt_list(const std::vector<double>& v) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt_number(v[i]);
    return out + "]";
}

/// A number in full: from_chars (no locale), an optional leading '+'.
bool parse_double(const std::string& tok, double& v) {
    const char* b = tok.data();
    const char* e = tok.data() + tok.size();
    if (b != e && *b == '+') ++b;
    const auto [ptr, ec] = std::from_chars(b, e, v);
    return b != e && ec == std::errc() && ptr == e;
}

} // namespace

std::vector<double> parse_number_list(const std::string& text, const std::string& where,
                                      const std::string& key) {
    std::string body = trim(text);
    if (!body.empty() && body.front() == '[' && body.back() == ']')
        body = body.substr(1, body.size() - 2);
    std::vector<double> out;
    std::string tok;
    auto flush = [&] {
        if (tok.empty()) return;
        double v = 0.0;
        if (!parse_double(tok, v) || !std::isfinite(v))
            throw InputError((where.empty() ? "" : where + ": ") + key + ": '" + tok + "' in '" +
                             text + "' is not a number");
        out.push_back(v);
        tok.clear();
    };
    for (char c : body) {
        if (c == ',' || c == ' ' || c == '\t')
            flush();
        else
            tok += c;
    }
    flush();
    return out;
}

ParamSet::ParamSet(std::vector<ParamSpec> schema) : schema_(std::move(schema)) {
    for (const auto& s : schema_) {
        if (s.kind == ParamKind::text)
            texts_[s.key] = s.default_text;
        else if (s.kind == ParamKind::number_list)
            lists_[s.key] = s.default_list;
        else
            numbers_[s.key] = s.default_number;
    }
}

const ParamSpec* ParamSet::find(const std::string& key) const {
    for (const auto& s : schema_)
        if (s.key == key) return &s;
    return nullptr;
}

const ParamSpec& ParamSet::spec(const std::string& key) const {
    const ParamSpec* s = find(key);
    if (!s) throw std::logic_error("parameter '" + key + "' is not in the schema");
    return *s;
}

double ParamSet::number(const std::string& key) const { return numbers_.at(spec(key).key); }
std::int64_t ParamSet::integer(const std::string& key) const {
    return static_cast<std::int64_t>(numbers_.at(spec(key).key));
}
bool ParamSet::flag(const std::string& key) const { return numbers_.at(spec(key).key) != 0.0; }
const std::string& ParamSet::text(const std::string& key) const {
    return texts_.at(spec(key).key);
}
const std::vector<double>& ParamSet::numbers(const std::string& key) const {
    return lists_.at(spec(key).key);
}
bool ParamSet::is_set(const std::string& key) const {
    auto it = set_.find(key);
    return it != set_.end() && it->second;
}

std::string ParamSet::allowed(const ParamSpec& s) {
    switch (s.kind) {
    case ParamKind::boolean: return "true or false";
    case ParamKind::text: {
        if (s.choices.empty()) return "a string";
        std::string out = "one of ";
        for (std::size_t i = 0; i < s.choices.size(); ++i) {
            if (i > 0) out += ", ";
            out += '"';
            out += s.choices[i];
            out += '"';
        }
        return out;
    }
    case ParamKind::integer: {
        std::string out = "an integer in [";
        out += fmt_integer(s.min);
        out += ", ";
        out += fmt_integer(s.max);
        out += ']';
        return out;
    }
    case ParamKind::number_list: {
        std::string out = "a list of numbers in [" + fmt_number(s.min) + ", " + fmt_number(s.max) +
                          "] " + s.unit;
        if (s.min_count > 0 || s.max_count > 0) {
            out += s.max_count == s.min_count ? ", " + std::to_string(s.min_count) + " of them"
                   : s.max_count == 0 ? ", at least " + std::to_string(s.min_count)
                                      : ", " + std::to_string(s.min_count) + " to " +
                                            std::to_string(s.max_count) + " of them";
        }
        return out;
    }
    case ParamKind::number: break;
    }
    std::string out = "a number in [";
    out += fmt_number(s.min);
    out += ", ";
    out += fmt_number(s.max);
    out += "] ";
    out += s.unit;
    return out;
}

void ParamSet::set_number(const std::string& key, double v, const std::string& where) {
    const ParamSpec* s = find(key);
    if (!s) throw InputError(where + ": unknown parameter '" + key + "'");
    if (s->kind == ParamKind::integer) {
        if (v != std::floor(v))
            throw InputError(where + ": '" + key + "' = " + fmt_number(v) + ", expected " +
                             allowed(*s));
        // Range before the cast: casting inf or 1e30 to int64 is undefined.
        if (v < s->min || v > s->max)
            throw InputError(where + ": '" + key + "' = " + fmt_number(v) +
                             " is out of range, expected " + allowed(*s));
        set_integer(key, static_cast<std::int64_t>(v), where);
        return;
    }
    if (s->kind != ParamKind::number)
        throw InputError(where + ": '" + key + "' = " + fmt_number(v) + ", expected " +
                         allowed(*s));
    if (!std::isfinite(v) || v < s->min || v > s->max)
        throw InputError(where + ": '" + key + "' = " + fmt_number(v) + " is out of range, expected " +
                         allowed(*s));
    numbers_[key] = v;
    set_[key] = true;
}

void ParamSet::set_integer(const std::string& key, std::int64_t v, const std::string& where) {
    const ParamSpec* s = find(key);
    if (!s) throw InputError(where + ": unknown parameter '" + key + "'");
    if (s->kind == ParamKind::number) {
        set_number(key, static_cast<double>(v), where);
        return;
    }
    if (s->kind != ParamKind::integer)
        throw InputError(where + ": '" + key + "' = " + std::to_string(v) + ", expected " +
                         allowed(*s));
    if (static_cast<double>(v) < s->min || static_cast<double>(v) > s->max)
        throw InputError(where + ": '" + key + "' = " + std::to_string(v) +
                         " is out of range, expected " + allowed(*s));
    numbers_[key] = static_cast<double>(v);
    set_[key] = true;
}

void ParamSet::set_flag(const std::string& key, bool v, const std::string& where) {
    const ParamSpec* s = find(key);
    if (!s) throw InputError(where + ": unknown parameter '" + key + "'");
    if (s->kind != ParamKind::boolean)
        throw InputError(where + ": '" + key + "' = " + (v ? "true" : "false") + ", expected " +
                         allowed(*s));
    numbers_[key] = v ? 1.0 : 0.0;
    set_[key] = true;
}

void ParamSet::set_text(const std::string& key, const std::string& v, const std::string& where) {
    const ParamSpec* s = find(key);
    if (!s) throw InputError(where + ": unknown parameter '" + key + "'");
    if (s->kind == ParamKind::number_list) { // the comma-separated form of older case files
        set_numbers(key, parse_number_list(v, where, key), where);
        return;
    }
    if (s->kind != ParamKind::text)
        throw InputError(where + ": '" + key + "' = \"" + v + "\", expected " + allowed(*s));
    if (!s->choices.empty()) {
        bool ok = false;
        for (const auto& c : s->choices) ok = ok || c == v;
        if (!ok)
            throw InputError(where + ": '" + key + "' = \"" + v + "\", expected " + allowed(*s));
    }
    texts_[key] = v;
    set_[key] = true;
}

void ParamSet::set_numbers(const std::string& key, const std::vector<double>& v,
                           const std::string& where) {
    const ParamSpec* s = find(key);
    if (!s) throw InputError(where + ": unknown parameter '" + key + "'");
    if (s->kind != ParamKind::number_list)
        throw InputError(where + ": '" + key + "' = " + fmt_list(v) + ", expected " +
                         allowed(*s));
    for (double x : v)
        if (!std::isfinite(x) || x < s->min || x > s->max)
            throw InputError(where + ": '" + key + "' = " + fmt_list(v) + ": " + fmt_number(x) +
                             " is out of range, expected " + allowed(*s));
    if (v.size() < s->min_count || (s->max_count > 0 && v.size() > s->max_count))
        throw InputError(where + ": '" + key + "' = " + fmt_list(v) + " has " +
                         std::to_string(v.size()) + " entries, expected " + allowed(*s));
    lists_[key] = v;
    set_[key] = true;
}

void ParamSet::set_from_text(const std::string& key, const std::string& value,
                             const std::string& where) {
    const ParamSpec* s = find(key);
    if (!s) {
        // Suggest the keys of the same section, the usual cause being a typo.
        const auto dot = key.rfind('.');
        const std::string section = dot == std::string::npos ? "" : key.substr(0, dot + 1);
        std::string known;
        for (const auto& k : schema_)
            if (!section.empty() && k.key.rfind(section, 0) == 0)
                known += (known.empty() ? "" : ", ") + k.key;
        throw InputError(where + ": unknown parameter '" + key + "'" +
                         (known.empty() ? "" : " (known keys here: " + known + ")"));
    }
    const std::string v = trim(value);
    switch (s->kind) {
    case ParamKind::number: {
        double x = 0.0;
        if (!parse_double(v, x))
            throw InputError(where + ": '" + key + "' = '" + value + "' is not a number, expected " +
                             allowed(*s));
        set_number(key, x, where);
        return;
    }
    case ParamKind::integer: {
        double x = 0.0;
        if (!parse_double(v, x) || x != std::floor(x))
            throw InputError(where + ": '" + key + "' = '" + value +
                             "' is not an integer, expected " + allowed(*s));
        set_number(key, x, where);
        return;
    }
    case ParamKind::boolean:
        if (v != "true" && v != "false")
            throw InputError(where + ": '" + key + "' = '" + value + "', expected true or false");
        set_flag(key, v == "true", where);
        return;
    case ParamKind::text: {
        std::string t = v;
        if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
        set_text(key, t, where);
        return;
    }
    case ParamKind::number_list: set_numbers(key, parse_number_list(v, where, key), where); return;
    }
}

void ParamSet::copy_from(const ParamSet& from, const std::string& from_key, const std::string& key,
                         const std::string& where) {
    const ParamSpec& fs = from.spec(from_key);
    switch (fs.kind) {
    case ParamKind::text: set_text(key, from.text(from_key), where); break;
    case ParamKind::boolean: set_flag(key, from.flag(from_key), where); break;
    case ParamKind::integer: set_integer(key, from.integer(from_key), where); break;
    case ParamKind::number: set_number(key, from.number(from_key), where); break;
    case ParamKind::number_list: set_numbers(key, from.numbers(from_key), where); break;
    }
}

std::string ParamSet::value_toml(const std::string& key) const {
    const ParamSpec& s = spec(key);
    switch (s.kind) {
    case ParamKind::number: return fmt_number(numbers_.at(s.key));
    case ParamKind::integer: return std::to_string(integer(s.key));
    case ParamKind::boolean: return flag(s.key) ? "true" : "false";
    case ParamKind::text: return toml_string(texts_.at(s.key));
    case ParamKind::number_list: return fmt_list(lists_.at(s.key));
    }
    return {};
}

std::string ParamSet::to_toml() const {
    std::string out = "# dempnm case file: every parameter with its unit, allowed range and default.\n"
                      "# SI units. Delete the lines you do not change.\n";
    // Keys without a section first (TOML puts them before any [table]), then one [table] per
    // section in order of first appearance: a table may not be opened twice.
    std::vector<std::string> sections{""};
    for (const auto& s : schema_) {
        const auto dot = s.key.rfind('.');
        const std::string sec = dot == std::string::npos ? "" : s.key.substr(0, dot);
        if (std::find(sections.begin(), sections.end(), sec) == sections.end())
            sections.push_back(sec);
    }
    for (const auto& section : sections) {
        if (!section.empty()) out += "\n[" + section + "]\n";
        for (const auto& s : schema_) {
            const auto dot = s.key.rfind('.');
            const std::string sec = dot == std::string::npos ? "" : s.key.substr(0, dot);
            if (sec != section) continue;
            const std::string name = dot == std::string::npos ? s.key : s.key.substr(dot + 1);
            out += "# " + s.doc + " [" + s.unit + "]; " + allowed(s) + "\n";
            out += name + " = " + value_toml(s.key) + "\n";
        }
    }
    return out;
}

std::vector<ParamSpec> join_schemas(std::initializer_list<std::vector<ParamSpec>> parts) {
    std::vector<ParamSpec> out;
    for (const auto& p : parts)
        for (const auto& spec : p) {
            bool seen = false;
            for (const auto& o : out) seen = seen || o.key == spec.key;
            if (!seen) out.push_back(spec); // a key shared by two layers is one parameter
        }
    return out;
}

} // namespace dempnm
