#pragma once
// Running a plotting script with Debian's /usr/bin/python3 (which has matplotlib) without a shell:
// posix_spawn with an argument vector, so no path or name is ever parsed by a shell.
#include <string>
#include <vector>

namespace dempnm::app {

/// Run /usr/bin/python3 DEMPNM_SOURCE_DIR/tools/plot/<script> args... and wait. Returns false
/// (and, unless quiet, says why on stderr) when the interpreter or script is missing or the
/// script fails; plots are a convenience, so the caller goes on.
bool run_plot_script(const std::string& script, const std::vector<std::string>& args, bool quiet);

} // namespace dempnm::app
