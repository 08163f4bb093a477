#include "dempnm/lab/process.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace dempnm::lab {
namespace {

std::filesystem::path& executable_override() {
    static std::filesystem::path p;
    return p;
}

} // namespace

void set_executable_path(const std::filesystem::path& exe) {
    executable_override() = exe;
}

std::filesystem::path executable_path() {
    if (!executable_override().empty())
        return executable_override();
    std::error_code ec;
    auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec)
        throw std::runtime_error("cannot find this executable (/proc/self/exe)");
    return p;
}

std::filesystem::path find_plot_script(const std::string& name) {
    std::error_code ec;
    std::filesystem::path exe;
    try {
        exe = executable_path();
    } catch (const std::runtime_error&) { // no /proc: the source tree only
    }
    if (!exe.empty()) {
        const auto installed = exe.parent_path().parent_path() / "share/dempnm/plot" / name;
        if (std::filesystem::exists(installed, ec))
            return installed;
    }
    const auto source = std::filesystem::path(DEMPNM_SOURCE_DIR) / "tools/plot" / name;
    if (std::filesystem::exists(source, ec))
        return source;
    return {};
}

pid_t spawn_process(const std::vector<std::string>& argv, const std::filesystem::path& log) {
    std::vector<char*> args;
    for (const auto& a : argv)
        args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (!log.empty()) {
        posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                         O_WRONLY | O_CREAT | O_APPEND, 0644);
        posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    }
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0)
        throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
    return pid;
}

int wait_process(pid_t pid, bool block) {
    int status = 0;
    pid_t r;
    do {
        r = waitpid(pid, &status, block ? 0 : WNOHANG);
    } while (r < 0 && errno == EINTR);
    if (r == 0)
        return -1;
    if (r < 0)
        throw std::runtime_error("waitpid failed: " + std::string(std::strerror(errno)));
    if (WIFEXITED(status))
        return WEXITSTATUS(status);
    if (WIFSIGNALED(status))
        return 128 + WTERMSIG(status);
    return 1;
}

bool run_plot(const std::string& who, const std::string& script,
              const std::vector<std::string>& args, bool quiet) {
    const std::filesystem::path py = "/usr/bin/python3";
    const std::filesystem::path tool = find_plot_script(script);
    std::error_code ec;
    if (!std::filesystem::exists(py, ec) || tool.empty()) {
        if (!quiet)
            std::fprintf(stderr, "%s: plot %s skipped (no %s)\n", who.c_str(), script.c_str(),
                         tool.empty() ? script.c_str() : py.c_str());
        return false;
    }
    std::vector<std::string> argv{py.string(), tool.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    int rc = 1;
    try {
        rc = wait_process(spawn_process(argv, {}));
    } catch (const std::exception& e) {
        if (!quiet)
            std::fprintf(stderr, "%s: plot %s: %s\n", who.c_str(), script.c_str(), e.what());
        return false;
    }
    if (rc != 0 && !quiet)
        std::fprintf(stderr, "%s: plot %s failed (is python3-matplotlib installed?)\n", who.c_str(),
                     script.c_str());
    return rc == 0;
}

} // namespace dempnm::lab
