#pragma once
// The throughput benchmarks of `dempnm bench dem|pnm` as functions, each returning its one JSON
// line. The options are those of the command line (apps/dempnm/cmd_bench_*.cpp), checked for range
// there; `params` hold the schema's parameters with the command's --set overrides: the DEM schema
// (bench_dem, for the timed run) or the swrc schema (bench_pnm).
#include "dempnm/core/parameters.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace dempnm::lab {

/// DEM step throughput on a packing (or a generated compressed packing): particles, steps,
/// threads, pair_kernel, contacts_per_particle, seconds, particle_steps_per_second, ...
struct BenchDemOptions {
    std::string packing;
    /// A `dempnm prepare` run folder: time its specimen.checkpoint as it is (its particles,
    /// walls, contact history and parameters), the state the lab tests start from. Excludes
    /// packing, box, squeeze, write_packing and the DEM --set overrides; the
    /// network of beta "network" is then the specimen's cylinder.
    std::string specimen;
    std::string box;
    std::int64_t steps = 2000;
    int threads = 0;
    std::int64_t generate = 20000;
    std::string write_packing;
    std::int64_t seed = 1;
    bool phases = false;
    double squeeze = 0.0;
    std::int64_t warmup = 50;
    double capillary = 0.0;     ///< suction [Pa]; 0: dry
    std::string beta = "drawn"; ///< "drawn" (uniform in [0, 1]) or "network"
    std::string beta_rule = "smaller";
    std::string kernel; ///< pair kernel to force (portable, avx2, avx512); empty: the CPU's best
    std::string model = "interfacial_area"; ///< coupling.model with --beta network
    std::int64_t refresh_interval = 500;    ///< pore_pressure: steps between fluid refreshes
};
std::string bench_dem(const BenchDemOptions& o, const ParamSet& params);

/// Pore-network extraction (triangulation + all geometry) and the whole event-driven primary
/// drainage curve with trapping. Times are the best of `repeat` runs.
struct BenchPnmOptions {
    std::string packing, box, cylinder, axis = "z", write_packing;
    std::int64_t generate = 20000;
    std::int64_t seed = 1;
    double porosity = 0.394;
    int repeat = 3;
    int threads = 0;
};
std::string bench_pnm(const BenchPnmOptions& o, const ParamSet& params);

/// The round trip of one cache line between two CPUs [ns]: two threads pinned to cpu_a and
/// cpu_b pass a counter through one atomic, `round_trips` times, `repeat` times (median, min,
/// max). On a virtual machine it tells how far apart the host has put the two CPUs, which the
/// two-thread DEM step follows.
struct BenchCoresOptions {
    int cpu_a = 0, cpu_b = 1;
    std::int64_t round_trips = 100000;
    int repeat = 5;
};
std::string bench_cores(const BenchCoresOptions& o);

} // namespace dempnm::lab
