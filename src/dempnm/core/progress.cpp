#include "dempnm/core/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unistd.h>

namespace dempnm {
namespace {

ProgressSink& sink() {
    static ProgressSink s;
    return s;
}

} // namespace

ProgressSink set_progress_sink(ProgressSink s) {
    std::swap(sink(), s);
    return s;
}

Progress::Progress(std::string stage, bool quiet, double interval_s)
    : stage_(std::move(stage)), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0),
      interval_(tty_ ? 0.2 : interval_s) {}

Progress::~Progress() {
    if (tty_ && !quiet_ && !finished_ && last_print_ > -1e29)
        std::fputc('\n', stderr);
}

std::string Progress::format_duration(double s) {
    char buf[32];
    if (!(s >= 0.0) || s > 3.6e7)
        return "?";
    // Below a minute with one decimal, unless that rounds to "60.0s".
    if (s < 59.95) {
        std::snprintf(buf, sizeof buf, "%.1fs", s);
        return buf;
    }
    const long total = std::lround(s); // whole seconds
    if (total < 3600)
        std::snprintf(buf, sizeof buf, "%ldm%02lds", total / 60, total % 60);
    else
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", total / 3600, total / 60 % 60);
    return buf;
}

void Progress::update(double fraction, const std::string& figures) {
    if (quiet_ && !sink())
        return;
    const double t = timer_.seconds();
    fraction = std::clamp(fraction, 0.0, 1.0);
    if (sink() && t - last_sink_ >= 0.2) {
        last_sink_ = t;
        sink()(stage_, fraction, figures, false);
    }
    if (quiet_ || t - last_print_ < interval_)
        return;
    last_print_ = t;
    const double left = fraction > 1e-6 ? t * (1.0 - fraction) / fraction : -1.0;
    if (tty_)
        std::fprintf(stderr, "\r\033[K[%s] %5.1f%%  %s  elapsed %s  left ~%s", stage_.c_str(),
                     100.0 * fraction, figures.c_str(), format_duration(t).c_str(),
                     format_duration(left).c_str());
    else
        std::fprintf(stderr, "[%s] %5.1f%%  %s  elapsed %s  left ~%s\n", stage_.c_str(),
                     100.0 * fraction, figures.c_str(), format_duration(t).c_str(),
                     format_duration(left).c_str());
    std::fflush(stderr);
}

void Progress::finish(const std::string& figures) {
    if (sink())
        sink()(stage_, 1.0, figures, true);
    if (quiet_)
        return;
    finished_ = true;
    std::fprintf(stderr, "%s[%s] done  %s  in %s\n", tty_ ? "\r\033[K" : "", stage_.c_str(),
                 figures.c_str(), format_duration(timer_.seconds()).c_str());
    std::fflush(stderr);
}

} // namespace dempnm
