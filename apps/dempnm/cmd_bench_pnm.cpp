// dempnm bench pnm [--packing FILE.csv | --generate N] [--box ... | --cylinder ...] [--axis z]:
// pore-network extraction (triangulation + all geometry) and the whole event-driven primary
// drainage curve with trapping, one JSON line (lab/bench.hpp). Times are the best of --repeat runs.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/lab/bench.hpp"
#include "dempnm/lab/swrc.hpp"

#include <cstdio>
#include <memory>

namespace dempnm::app {

void register_bench_pnm(CLI::App& bench) {
    struct Options {
        lab::BenchPnmOptions b;
        std::vector<std::string> sets;
    };
    auto o = std::make_shared<Options>();
    auto& b = o->b;
    auto* cmd = bench.add_subcommand(
        "pnm", "Pore-network extraction and event-driven primary drainage (one JSON line)");
    cmd->add_option("--packing", b.packing, "Packing CSV (x,y,z,r in m); default: generated")
        ->check(CLI::ExistingFile);
    cmd->add_option("--generate", b.generate, "Generate a random dense packing of N spheres")
        ->check(whole_in(4, 100000000))
        ->capture_default_str();
    cmd->add_option("--porosity", b.porosity, "Porosity of the generated packing")
        ->check(finite_in(0.3, 0.9))
        ->capture_default_str();
    cmd->add_option("--seed", b.seed, "Seed of the generated packing")
        ->check(whole_in(0))
        ->capture_default_str();
    cmd->add_option("--box", b.box, "Box walls xmin,ymin,zmin,xmax,ymax,zmax [m]");
    cmd->add_option("--cylinder", b.cylinder, "Cylinder cx,cy,radius,min,max [m]");
    cmd->add_option("--axis", b.axis, "Vertical axis x|y|z")->capture_default_str();
    cmd->add_option("--repeat", b.repeat, "Runs; the best time is reported")
        ->check(whole_in(1, 1000))
        ->capture_default_str();
    cmd->add_option("--threads", b.threads, "Threads (0: all cores)")->check(whole_in(0, 4096));
    cmd->add_option("--write-packing", b.write_packing, "Also write the packing used (CSV)");
    add_set_option(cmd, o->sets); // any key of the swrc schema (network.*, invasion.*, ...)
    cmd->callback([o] {
        ParamSet params(lab::swrc_schema());
        apply_sets(params, o->sets);
        std::printf("%s\n", lab::bench_pnm(o->b, params).c_str());
    });
}

} // namespace dempnm::app
