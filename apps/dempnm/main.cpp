// dempnm: the command-line front end. Nothing but argument parsing and dispatch lives here; every
// subcommand is one cmd_<name>.cpp file.
#include "commands.hpp"
#include "dempnm/core/error.hpp"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    CLI::App app{"dempnm: coupled DEM and pore-network simulation of unsaturated granular soils"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "dempnm 0.1.0");

    // The table of subcommands: one line each.
    dempnm::app::register_run(app);
    dempnm::app::register_print_defaults(app);
    dempnm::app::register_bench(app);
    dempnm::app::register_prepare(app);
    dempnm::app::register_swrc(app);
    dempnm::app::register_study(app);
    dempnm::app::register_wet(app);
    dempnm::app::register_triaxial(app);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const dempnm::InputError& e) {
        std::fprintf(stderr, "dempnm: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dempnm: failed: %s\n", e.what());
        return 1;
    }
    return 0;
}
