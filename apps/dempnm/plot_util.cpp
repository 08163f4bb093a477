#include "plot_util.hpp"

#include "process.hpp"

namespace dempnm::app {

// One spawn path for every plot (process.hpp): the script is found next to an installed
// executable (share/dempnm/plot) or in the source tree.
bool run_plot_script(const std::string& script, const std::vector<std::string>& args, bool quiet) {
    return run_plot("plot", script, args, quiet);
}

} // namespace dempnm::app
