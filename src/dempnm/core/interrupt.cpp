#include "dempnm/core/interrupt.hpp"

#include <atomic>

namespace dempnm {
namespace {

std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "request_stop must be async-signal-safe");

} // namespace

void request_stop(int signal) noexcept {
    g_stop.store(signal != 0 ? signal : -1, std::memory_order_relaxed);
}

int stop_requested() noexcept {
    return g_stop.load(std::memory_order_relaxed);
}

void clear_stop() noexcept {
    g_stop.store(0, std::memory_order_relaxed);
}

void throw_if_stopped(const std::string& stage) {
    const int sig = stop_requested();
    if (sig != 0)
        throw Interrupted(stage + ": stopped by signal " + std::to_string(sig) +
                              "; rerun the same command to resume",
                          sig);
}

} // namespace dempnm
