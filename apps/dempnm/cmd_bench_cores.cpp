// dempnm bench cores [--cpus A,B]: the round trip of one cache line between two CPUs, one JSON
// line (lab/bench.hpp). The two-thread DEM step follows it on a virtual machine.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/parameters.hpp"
#include "dempnm/lab/bench.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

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
        const auto expected = [&o] {
            return InputError("--cpus: found '" + o->cpus + "', expected two CPU numbers A,B");
        };
        std::vector<double> cpus;
        try {
            cpus = parse_number_list(o->cpus, "", "--cpus");
        } catch (const InputError&) {
            throw expected();
        }
        if (cpus.size() != 2 || cpus[0] != std::floor(cpus[0]) || cpus[1] != std::floor(cpus[1]) ||
            std::abs(cpus[0]) > 1e6 || std::abs(cpus[1]) > 1e6)
            throw expected();
        o->b.cpu_a = static_cast<int>(cpus[0]);
        o->b.cpu_b = static_cast<int>(cpus[1]);
        std::printf("%s\n", lab::bench_cores(o->b).c_str());
    });
}

} // namespace dempnm::app
