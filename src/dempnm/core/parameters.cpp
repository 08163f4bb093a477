#include "dempnm/core/parameters.hpp"

#include "dempnm/core/error.hpp"

#include <cmath>
#include <cstdio>

namespace dempnm {
namespace {

std::string fmt_number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    std::string s = buf;
    // TOML floats need a '.' or an exponent.
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

} // namespace

ParamSet::ParamSet(std::vector<ParamSpec> schema) : schema_(std::move(schema)) {
    for (const auto& s : schema_) {
        if (s.kind == ParamKind::text)
            texts_[s.key] = s.default_text;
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
        for (std::size_t i = 0; i < s.choices.size(); ++i)
            out += (i ? ", \"" : "\"") + s.choices[i] + "\"";
        return out;
    }
    case ParamKind::integer:
        return "an integer in [" + fmt_number(s.min).substr(0, fmt_number(s.min).size() - 2) +
               ", " + fmt_number(s.max).substr(0, fmt_number(s.max).size() - 2) + "]";
    case ParamKind::number: break;
    }
    return "a number in [" + fmt_number(s.min) + ", " + fmt_number(s.max) + "] " + s.unit;
}

void ParamSet::set_number(const std::string& key, double v, const std::string& where) {
    const ParamSpec* s = find(key);
    if (!s) throw InputError(where + ": unknown parameter '" + key + "'");
    if (s->kind == ParamKind::integer) {
        if (v != std::floor(v))
            throw InputError(where + ": '" + key + "' = " + fmt_number(v) + ", expected " +
                             allowed(*s));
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

std::string ParamSet::to_toml() const {
    std::string out = "# dempnm case file: every parameter with its unit, allowed range and default.\n"
                      "# SI units. Delete the lines you do not change.\n";
    std::string section;
    for (const auto& s : schema_) {
        const auto dot = s.key.rfind('.');
        const std::string sec = dot == std::string::npos ? "" : s.key.substr(0, dot);
        const std::string name = dot == std::string::npos ? s.key : s.key.substr(dot + 1);
        if (sec != section) {
            out += "\n[" + sec + "]\n";
            section = sec;
        }
        out += "# " + s.doc + " [" + s.unit + "]; " + allowed(s) + "\n";
        out += name + " = ";
        switch (s.kind) {
        case ParamKind::number: out += fmt_number(numbers_.at(s.key)); break;
        case ParamKind::integer: out += std::to_string(integer(s.key)); break;
        case ParamKind::boolean: out += flag(s.key) ? "true" : "false"; break;
        case ParamKind::text: out += "\"" + texts_.at(s.key) + "\""; break;
        }
        out += "\n";
    }
    return out;
}

std::vector<ParamSpec> join_schemas(std::initializer_list<std::vector<ParamSpec>> parts) {
    std::vector<ParamSpec> out;
    for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
}

} // namespace dempnm
