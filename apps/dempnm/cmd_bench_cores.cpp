// dempnm bench cores [--cpus A,B]: the round trip of one cache line between two CPUs, one JSON
// line (lab/bench.hpp). The two-thread DEM step follows it on a virtual machine.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/lab/bench.hpp"

#include <cstdio>
#include <memory>
#include <string>

namespace dempnm::app {

void register_bench_cores(CLI::App& bench) {
    struct Options {
        lab::BenchCoresOptions b;
        std::string cpus = "0,1";
    };
    auto o = std::make_shared<Options>();
    auto* cmd = bench.add_subcommand(
        "cores", "Round trip of a cache line between two CPUs [ns] (one JSON line)");
    cmd->add_option("--cpus", o->cpus, "the two CPUs, A,B")->capture_default_str();
    cmd->add_option("--round-trips", o->b.round_trips, "round trips per repeat")
        ->check(whole_in(1, 1000000000))
        ->capture_default_str();
    cmd->add_option("--repeat", o->b.repeat, "repeats (the median is reported)")
        ->check(whole_in(1, 1000))
        ->capture_default_str();
    cmd->callback([o] {
        const auto comma = o->cpus.find(',');
        std::size_t used_a = 0, used_b = 0;
        bool ok = comma != std::string::npos;
        try {
            if (ok) {
                o->b.cpu_a = std::stoi(o->cpus.substr(0, comma), &used_a);
                o->b.cpu_b = std::stoi(o->cpus.substr(comma + 1), &used_b);
                ok = used_a == comma && used_b == o->cpus.size() - comma - 1;
            }
        } catch (const std::exception&) {
            ok = false;
        }
        if (!ok)
            throw InputError("--cpus: found '" + o->cpus + "', expected two CPU numbers A,B");
        std::printf("%s\n", lab::bench_cores(o->b).c_str());
    });
}

} // namespace dempnm::app
