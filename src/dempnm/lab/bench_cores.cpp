// `dempnm bench cores`: the round trip of one cache line between two CPUs (lab/bench.hpp).
//
// Two threads, each pinned to one of the CPUs, pass a counter back and forth through one atomic
// in its own cache line: each round trip moves the line to the other core and back. On a
// virtual machine the host places the virtual CPUs on its cores, and the two-thread DEM step
// (whose threads read what the other wrote in the step before: positions of the particles next
// to their share, pair forces across it) follows this latency (docs/architecture.md).
#include "dempnm/core/error.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/lab/bench.hpp"

#include <algorithm>
#include <atomic>
#include <memory>
#include <pthread.h>
#include <sched.h>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace dempnm::lab {
namespace {

/// Pin the calling thread to `cpu`; false where the system refuses (no such CPU, not allowed).
bool pin_to(int cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

/// The calling thread's CPU affinity, put back when this goes out of scope (bench_cores pins
/// the thread that calls it).
class KeepAffinity {
  public:
    KeepAffinity() { saved_ = pthread_getaffinity_np(pthread_self(), sizeof set_, &set_) == 0; }
    ~KeepAffinity() {
        if (saved_)
            pthread_setaffinity_np(pthread_self(), sizeof set_, &set_);
    }
    KeepAffinity(const KeepAffinity&) = delete;
    KeepAffinity& operator=(const KeepAffinity&) = delete;

  private:
    cpu_set_t set_{};
    bool saved_ = false;
};

struct alignas(64) Line {
    std::atomic<std::int64_t> value{0};
};

} // namespace

std::string bench_cores(const BenchCoresOptions& o) {
    const long online = sysconf(_SC_NPROCESSORS_ONLN);
    for (int cpu : {o.cpu_a, o.cpu_b})
        if (cpu < 0 || cpu >= CPU_SETSIZE || (online > 0 && cpu >= online))
            throw InputError("--cpus: found CPU " + std::to_string(cpu) + ", expected 0.." +
                             std::to_string(online - 1) + " (the CPUs online)");
    if (o.cpu_a == o.cpu_b)
        throw InputError("--cpus: found " + std::to_string(o.cpu_a) +
                         " twice, expected two different CPUs");
    const KeepAffinity keep;
    const auto line = std::make_unique<Line>();
    std::atomic<std::int64_t>& v = line->value;
    const std::int64_t n = o.round_trips;
    std::atomic<bool> pinned{true};
    std::vector<double> ns;
    for (int rep = 0; rep < o.repeat; ++rep) {
        v.store(-1);
        // The partner answers every odd value with the next even one.
        std::thread partner([&] {
            if (!pin_to(o.cpu_b))
                pinned = false;
            v.store(0, std::memory_order_release); // ready: the clock starts after this
            for (std::int64_t k = 0; k < n; ++k) {
                while (v.load(std::memory_order_acquire) != 2 * k + 1)
                    ;
                v.store(2 * k + 2, std::memory_order_release);
            }
        });
        if (!pin_to(o.cpu_a))
            pinned = false;
        while (v.load(std::memory_order_acquire) != 0)
            ;
        Timer t;
        for (std::int64_t k = 0; k < n; ++k) {
            v.store(2 * k + 1, std::memory_order_release);
            while (v.load(std::memory_order_acquire) != 2 * k + 2)
                ;
        }
        ns.push_back(t.seconds() * 1e9 / static_cast<double>(n));
        partner.join();
    }
    if (!pinned)
        throw InputError("--cpus " + std::to_string(o.cpu_a) + "," + std::to_string(o.cpu_b) +
                         ": the system refused to pin a thread to these CPUs");
    std::sort(ns.begin(), ns.end());
    io::JsonObject j;
    j.add("benchmark", "cores")
        .add("cpu_a", o.cpu_a)
        .add("cpu_b", o.cpu_b)
        .add("round_trips", n)
        .add("repeat", o.repeat)
        .add("round_trip_ns_median", ns[ns.size() / 2])
        .add("round_trip_ns_min", ns.front())
        .add("round_trip_ns_max", ns.back());
    return j.line();
}

} // namespace dempnm::lab
