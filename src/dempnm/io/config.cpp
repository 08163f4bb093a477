#include "dempnm/io/config.hpp"

#include "dempnm/core/error.hpp"

#include <fstream>
#include <sstream>
#include <toml++/toml.h>

namespace dempnm::io {
namespace {

std::string at(const std::string& name, const toml::node& node) {
    const auto& src = node.source();
    return name + ":" + std::to_string(src.begin.line);
}

void walk(const toml::table& table, const std::string& prefix, const std::string& name,
          ParamSet& params) {
    for (const auto& [k, node] : table) {
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        const std::string where = at(name, node);
        if (const auto* sub = node.as_table()) {
            walk(*sub, key, name, params);
            continue;
        }
        const ParamSpec* spec = params.find(key);
        if (!spec) {
            // Suggest the keys of the same section, the usual cause being a typo.
            std::string known;
            for (const auto& s : params.schema())
                if (s.key.rfind(prefix.empty() ? "" : prefix + ".", 0) == 0)
                    known += (known.empty() ? "" : ", ") + s.key;
            throw InputError(where + ": unknown key '" + key + "'" +
                             (known.empty() ? "" : " (known keys here: " + known + ")"));
        }
        switch (spec->kind) {
        case ParamKind::number:
            if (auto v = node.value_exact<double>())
                params.set_number(key, *v, where);
            else if (auto i = node.value_exact<int64_t>())
                params.set_number(key, static_cast<double>(*i), where);
            else
                throw InputError(where + ": '" + key + "' must be a number, expected " +
                                 ParamSet::allowed(*spec));
            break;
        case ParamKind::integer:
            if (auto i = node.value_exact<int64_t>())
                params.set_integer(key, *i, where);
            else
                throw InputError(where + ": '" + key + "' must be an integer, expected " +
                                 ParamSet::allowed(*spec));
            break;
        case ParamKind::boolean:
            if (auto b = node.value_exact<bool>())
                params.set_flag(key, *b, where);
            else
                throw InputError(where + ": '" + key + "' must be true or false");
            break;
        case ParamKind::number_list:
            if (const auto* arr = node.as_array()) {
                std::vector<double> v;
                for (const auto& item : *arr) {
                    if (auto d = item.value_exact<double>())
                        v.push_back(*d);
                    else if (auto i = item.value_exact<int64_t>())
                        v.push_back(static_cast<double>(*i));
                    else
                        throw InputError(at(name, item) + ": '" + key +
                                         "': every entry must be a number, expected " +
                                         ParamSet::allowed(*spec));
                }
                params.set_numbers(key, v, where);
            } else if (auto s = node.value_exact<std::string>()) {
                params.set_text(key, *s, where); // older files: "1e3,2e3"
            } else {
                throw InputError(where + ": '" + key + "' must be an array of numbers, expected " +
                                 ParamSet::allowed(*spec));
            }
            break;
        case ParamKind::text:
            if (auto s = node.value_exact<std::string>())
                params.set_text(key, *s, where);
            else
                throw InputError(where + ": '" + key + "' must be a string, expected " +
                                 ParamSet::allowed(*spec));
            break;
        }
    }
}

} // namespace

void read_case_text(const std::string& text, const std::string& name, ParamSet& params) {
    toml::table table;
    try {
        table = toml::parse(text, name);
    } catch (const toml::parse_error& e) {
        throw InputError(name + ":" + std::to_string(e.source().begin.line) + ": " +
                         std::string(e.description()));
    }
    walk(table, "", name, params);
}

void read_case_file(const std::filesystem::path& path, ParamSet& params) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw InputError(path.string() + ": is a folder, expected a TOML case file");
    std::ifstream in(path);
    if (!in) throw InputError(path.string() + ": cannot open case file");
    std::stringstream ss;
    ss << in.rdbuf();
    read_case_text(ss.str(), path.string(), params);
}

std::vector<std::string> case_file_sections(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path.string() + ": cannot open case file");
    std::stringstream ss;
    ss << in.rdbuf();
    toml::table table;
    try {
        table = toml::parse(ss.str(), path.string());
    } catch (const toml::parse_error& e) {
        throw InputError(path.string() + ":" + std::to_string(e.source().begin.line) + ": " +
                         std::string(e.description()));
    }
    std::vector<std::string> out;
    for (const auto& [k, node] : table)
        if (node.is_table()) out.emplace_back(k.str());
    return out;
}

} // namespace dempnm::io
