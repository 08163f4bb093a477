#include "dempnm/io/json.hpp"

#include <cmath>
#include <cstdio>

namespace dempnm::io {

std::string json_number(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\t': out += "\\t"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
                out += buf;
            } else {
                out += c;
            }
        }
    }
    return out + "\"";
}

JsonObject& JsonObject::add(const std::string& key, double value) {
    items_.emplace_back(key, json_number(value));
    nested_.push_back(false);
    return *this;
}
JsonObject& JsonObject::add(const std::string& key, std::int64_t value) {
    items_.emplace_back(key, std::to_string(value));
    nested_.push_back(false);
    return *this;
}
JsonObject& JsonObject::add(const std::string& key, bool value) {
    items_.emplace_back(key, value ? "true" : "false");
    nested_.push_back(false);
    return *this;
}
JsonObject& JsonObject::add_null(const std::string& key) {
    items_.emplace_back(key, "null");
    nested_.push_back(false);
    return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::string& value) {
    items_.emplace_back(key, json_string(value));
    nested_.push_back(false);
    return *this;
}
JsonObject& JsonObject::add(const std::string& key, const JsonObject& value) {
    items_.emplace_back(key, std::to_string(children_.size()));
    nested_.push_back(true);
    children_.push_back(value);
    return *this;
}
JsonObject& JsonObject::add(const std::string& key,
                            const std::vector<std::vector<double>>& rows) {
    std::string s = "[";
    for (std::size_t r = 0; r < rows.size(); ++r) {
        if (r > 0) s += ',';
        s += '[';
        for (std::size_t i = 0; i < rows[r].size(); ++i) {
            if (i > 0) s += ',';
            s += json_number(rows[r][i]);
        }
        s += ']';
    }
    items_.emplace_back(key, s + "]");
    nested_.push_back(false);
    return *this;
}

JsonObject& JsonObject::add(const std::string& key, const std::vector<double>& values) {
    std::string s = "[";
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (i > 0) s += ',';
        s += json_number(values[i]);
    }
    items_.emplace_back(key, s + "]");
    nested_.push_back(false);
    return *this;
}

std::string JsonObject::line() const {
    std::string out = "{";
    for (std::size_t i = 0; i < items_.size(); ++i) {
        if (i) out += ",";
        out += json_string(items_[i].first) + ":";
        out += nested_[i] ? children_[std::stoul(items_[i].second)].line() : items_[i].second;
    }
    return out + "}";
}

std::string JsonObject::pretty(int indent) const {
    const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
    std::string out = "{\n";
    for (std::size_t i = 0; i < items_.size(); ++i) {
        out += pad + json_string(items_[i].first) + ": ";
        out += nested_[i] ? children_[std::stoul(items_[i].second)].pretty(indent + 2)
                          : items_[i].second;
        out += i + 1 < items_.size() ? ",\n" : "\n";
    }
    return out + std::string(static_cast<std::size_t>(indent), ' ') + "}";
}

} // namespace dempnm::io
