#include "dempnm/lab/study/study_detail.hpp"

#include <cmath>
#include <cstdio>

namespace dempnm::lab::study_detail {

std::string num(double v, const char* f) {
    if (!std::isfinite(v))
        return "";
    char buf[48];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string show(double v, const char* f) {
    const std::string s = num(v, f);
    return s.empty() ? "–" : s;
}

std::string html_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '&':
            out += "&amp;";
            break;
        case '"':
            out += "&quot;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

} // namespace dempnm::lab::study_detail
