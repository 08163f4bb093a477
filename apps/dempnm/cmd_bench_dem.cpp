// dempnm bench dem: DEM step throughput on a packing (or a generated compressed packing), one JSON
// line (lab/bench.hpp): particles, steps, threads, pair_kernel, contacts_per_particle, seconds,
// particle_steps_per_second.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/lab/bench.hpp"

#include <cstdio>
#include <memory>

namespace dempnm::app {

void register_bench_dem(CLI::App& bench) {
    struct Options {
        lab::BenchDemOptions b;
        std::vector<std::string> sets;
    };
    auto o = std::make_shared<Options>();
    auto& b = o->b;
    auto* cmd = bench.add_subcommand("dem", "DEM step throughput (particle-steps per second)");
    auto* packing =
        cmd->add_option("--packing", b.packing, "packing CSV (x,y,z,r); default: generate one")
            ->check(CLI::ExistingFile);
    auto* specimen =
        cmd->add_option("--specimen", b.specimen,
                        "a 'dempnm prepare' run folder: time its specimen as it is (mould, "
                        "platens, contacts and parameters), the state the lab tests start from")
            ->check(CLI::ExistingDirectory)
            ->excludes(packing);
    cmd->add_option("--box", b.box, "walls xmin,ymin,zmin,xmax,ymax,zmax (default: bounding box)")
        ->excludes(specimen);
    cmd->add_option("--steps", b.steps, "timed steps")->check(whole_in(1))->capture_default_str();
    cmd->add_option("--threads", b.threads, "OpenMP threads (0 = all cores)")
        ->check(whole_in(0, 4096));
    cmd->add_option("--generate", b.generate,
                    "without --packing: spheres of the generated compressed packing")
        ->check(whole_in(10, 10000000))
        ->capture_default_str();
    cmd->add_option("--seed", b.seed, "seed of the generated packing")
        ->check(whole_in(0))
        ->capture_default_str();
    cmd->add_option("--write-packing", b.write_packing, "also write the packing used to this CSV")
        ->excludes(specimen);
    cmd->add_option("--squeeze", b.squeeze,
                    "move the walls in by this fraction of the box size (holds the packing "
                    "compressed)")
        ->check(finite_in(0.0, 0.1))
        ->capture_default_str()
        ->excludes(specimen);
    cmd->add_option("--warmup", b.warmup, "untimed steps before the timed ones")
        ->check(whole_in(0))
        ->capture_default_str();
    cmd->add_option("--capillary", b.capillary,
                    "suction [Pa] of a capillary attraction at the contacts (0 = dry)")
        ->check(finite_in(0.0, 1e9))
        ->capture_default_str();
    cmd->add_option("--beta", b.beta,
                    "with --capillary: beta 'drawn' at random or from the drained 'network'")
        ->check(CLI::IsMember({"drawn", "network"}))
        ->capture_default_str();
    cmd->add_option(
           "--model", b.model,
           "with --beta network: coupling.model, the paper's interfacial_area or "
           "pore_pressure (fluid forces refreshed every --refresh-interval steps, with the "
           "pendular bridges as coupling.pendular_bridges = auto)")
        ->check(CLI::IsMember({"interfacial_area", "pore_pressure"}))
        ->capture_default_str();
    cmd->add_option("--refresh-interval", b.refresh_interval,
                    "pore_pressure: steps between recomputations of the fluid forces")
        ->check(whole_in(1))
        ->capture_default_str();
    cmd->add_option("--beta-rule", b.beta_rule, "beta of a contact: smaller, min, mean or edge")
        ->check(CLI::IsMember({"smaller", "min", "mean", "edge"}))
        ->capture_default_str();
    cmd->add_option("--kernel", b.kernel,
                    "pair kernel to run: portable, avx2 or avx512 (default: the best this CPU "
                    "runs; also DEMPNM_PAIR_KERNEL)");
    cmd->add_flag("--phases", b.phases,
                  "also time the phases of a step (neighbours, contacts, integrate)");
    add_set_option(cmd, o->sets); // the DEM parameters of the timed run (contact.*, particle.*)
    cmd->callback([o] {
        if (!o->b.specimen.empty() && !o->sets.empty())
            throw InputError("--set: the DEM parameters of --specimen " + o->b.specimen +
                             " are its own; found " + std::to_string(o->sets.size()) +
                             " --set override(s), expected none");
        ParamSet params(dem::dem_schema());
        apply_sets(params, o->sets);
        std::printf("%s\n", lab::bench_dem(o->b, params).c_str());
    });
}

} // namespace dempnm::app
