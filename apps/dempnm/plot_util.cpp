#include "plot_util.hpp"

#include <cstdio>
#include <filesystem>
#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

namespace dempnm::app {

bool run_plot_script(const std::string& script, const std::vector<std::string>& args, bool quiet) {
    const std::string py = "/usr/bin/python3";
    const std::filesystem::path path =
        std::filesystem::path(DEMPNM_SOURCE_DIR) / "tools" / "plot" / script;
    if (!std::filesystem::exists(py) || !std::filesystem::exists(path)) {
        if (!quiet)
            std::fprintf(stderr, "plot: %s or %s missing, no plot\n", py.c_str(),
                         path.string().c_str());
        return false;
    }
    std::vector<std::string> argv_s = {py, path.string()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, py.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
        if (!quiet)
            std::fprintf(stderr, "plot: cannot start %s\n", py.c_str());
        return false;
    }
    int status = 0;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        if (!quiet)
            std::fprintf(stderr, "plot: %s failed (is python3-matplotlib installed?)\n",
                         script.c_str());
        return false;
    }
    return true;
}

} // namespace dempnm::app
