#pragma once
// A progress line for long runs: stage, key figures, fraction done and time left. On a terminal it
// redraws one line; when stderr is not a terminal it prints a plain line every `interval` seconds.
#include "dempnm/core/timer.hpp"

#include <functional>
#include <string>

namespace dempnm {

/// Where progress also goes, besides stderr (the Python module's `progress=` callable): the stage,
/// the fraction done, the key figures and whether it is the stage's final line. Called on the
/// thread that reports, at most every 0.2 s per stage (and once at its end), also when quiet.
using ProgressSink = std::function<void(const std::string& stage, double fraction,
                                        const std::string& figures, bool done)>;
/// Install `sink` (empty: none); returns the one it replaces.
ProgressSink set_progress_sink(ProgressSink sink);

class Progress {
  public:
    /// `stage` names the stage ("settling", "compression", ...); `quiet` silences all output.
    explicit Progress(std::string stage, bool quiet = false, double interval_s = 10.0);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    /// Report `fraction` done in [0, 1] and a short text of key figures; throttled internally.
    void update(double fraction, const std::string& figures);
    /// Print the final line of the stage.
    void finish(const std::string& figures);

    /// Format seconds as "1h02m", "3m05s" or "12.3s".
    static std::string format_duration(double seconds);

  private:
    std::string stage_;
    bool quiet_;
    bool tty_;
    double interval_;
    double last_print_ = -1e30;
    double last_sink_ = -1e30;
    bool finished_ = false;
    Timer timer_;
};

} // namespace dempnm
