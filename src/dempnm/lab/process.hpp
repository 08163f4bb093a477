#pragma once
// Child processes without a shell: an argument vector spawned with posix_spawn (so paths with
// spaces or quotes need no quoting), its output into a log file. Used for the plot scripts and for
// the triaxial tests of a study (lab/study/pipeline.hpp).
#include <filesystem>
#include <string>
#include <sys/types.h>
#include <vector>

namespace dempnm::lab {

/// The dempnm executable, for children that run dempnm itself: this process's own
/// (/proc/self/exe), unless set_executable_path() named another (the Python module, whose process
/// is the interpreter, names the dempnm built beside it).
std::filesystem::path executable_path();
void set_executable_path(const std::filesystem::path& exe);

/// A plot script: next to an installed executable (<prefix>/share/dempnm/plot/NAME, from
/// `cmake --install`), else in the source tree (tools/plot/NAME); empty when neither exists.
std::filesystem::path find_plot_script(const std::string& name);

/// Start argv[0] (an absolute path) with the arguments; stdout and stderr go to `log` (appended)
/// or, when `log` is empty, stay the parent's. Throws std::runtime_error if it cannot start.
pid_t spawn_process(const std::vector<std::string>& argv, const std::filesystem::path& log);

/// Wait for a child: its exit status, 128 + the signal number if a signal ended it; with
/// `block` false, -1 while it still runs.
int wait_process(pid_t pid, bool block = true);

/// Run /usr/bin/python3 SCRIPT ARGS... (Debian's python with matplotlib) and wait. A missing
/// interpreter or script, or a failing script, is reported on stderr (prefixed by `who`) and
/// returns false: the CSV tables are the results, the plots a view of them.
bool run_plot(const std::string& who, const std::string& script,
              const std::vector<std::string>& args, bool quiet);

} // namespace dempnm::lab
