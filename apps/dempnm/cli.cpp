#include "cli.hpp"

#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/core/interrupt.hpp"
#include "dempnm/dem/pair_kernel.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>

namespace dempnm::app {
namespace {

void add_commands(CLI::App& app) {
    app.require_subcommand(1);
    app.set_version_flag("--version", "dempnm 0.1.0");
    // The table of subcommands: one line each.
    register_run(app);
    register_print_defaults(app);
    register_bench(app);
    register_prepare(app);
    register_swrc(app);
    register_study(app);
    register_wet(app);
    register_triaxial(app);
    register_oedometer(app);
    register_localisation(app);
}

const char* const description =
    "dempnm: coupled DEM and pore-network simulation of unsaturated granular soils";

} // namespace

void run_command(const std::vector<std::string>& args) {
    CLI::App app{description, "dempnm"};
    add_commands(app);
    // The pair kernel is chosen once, from the CPU or DEMPNM_PAIR_KERNEL (refused here if bad).
    dem::active_pair_kernel();
    std::vector<std::string> reversed(args.rbegin(), args.rend()); // CLI11 reads from the back
    try {
        app.parse(reversed);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) { // --help, --version
            app.exit(e);
            return;
        }
        throw InputError(e.what());
    }
}

int cli_main(int argc, char** argv) {
    CLI::App app{description};
    add_commands(app);
    try {
        dem::active_pair_kernel();
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const InputError& e) {
        std::fprintf(stderr, "dempnm: error: %s\n", e.what());
        return 2;
    } catch (const Interrupted& e) {
        std::fprintf(stderr, "dempnm: stopped: %s\n", e.what());
        return 128 + std::max(e.signal(), 0);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dempnm: failed: %s\n", e.what());
        return 1;
    }
    return 0;
}

} // namespace dempnm::app
