// dempnm bench dem|pnm|cores: throughput benchmarks printing one JSON line each.
#include "commands.hpp"

namespace dempnm::app {
void register_bench(CLI::App& app) {
    auto* bench = app.add_subcommand("bench", "Benchmarks (one JSON line each)");
    bench->require_subcommand(1);
    register_bench_dem(*bench);
    register_bench_pnm(*bench);
    register_bench_cores(*bench);
}
} // namespace dempnm::app
