// dempnm localisation [case.toml] --run DIR: is a triaxial run's deformation uniform, bulging or
// in a shear band (lab/localisation.hpp)? Reads the run's particle snapshots; writes
// localisation.csv, localisation.json and the local strain fields (strain.pvd) into the run
// folder. `dempnm triaxial` runs it at the end of every test; this command reruns it, e.g. with
// other settings (--set localisation.radius=2, or the aliases --radius, --window,
// --critical-window).
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/lab/localisation.hpp"

#include <cstdio>
#include <memory>

namespace dempnm::app {

void print_localisation(const std::vector<lab::LocalisationInterval>& rows) {
    std::printf("%-9s %7s %7s %8s %8s %8s %8s  %-10s %5s\n", "interval", "from", "to", "eps_q",
                "contrast", "noise", "cov", "pattern", "dip");
    for (const auto& r : rows)
        std::printf("%-9s %7.4f %7.4f %8.4f %8.3f %8.3f %8.3f  %-10s %5.1f\n", r.kind.c_str(),
                    r.strain_from, r.strain_to, r.specimen_shear, r.band.contrast, r.band.noise_max,
                    r.shear_cov, r.band.pattern.c_str(), r.band.dip_deg);
}

void register_localisation(CLI::App& app) {
    struct Options {
        CaseOptions c;
        std::string run;
        std::string aliases[3]; ///< --radius, --window, --critical-window (typed by the schema)
    };
    static const char* const keys[3][2] = {{"--radius", "localisation.radius"},
                                           {"--window", "localisation.window"},
                                           {"--critical-window", "localisation.critical_window"}};
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "localisation", "Local strain and shear-band search of a triaxial run's snapshots");
    add_case_options(cmd, o->c, "localisation");
    cmd->add_option("--run", o->run, "a 'dempnm triaxial' run folder (required)")
        ->required()
        ->check(CLI::ExistingDirectory);
    for (int k = 0; k < 3; ++k)
        cmd->add_option(keys[k][0], o->aliases[k], std::string("the same as --set ") + keys[k][1]);
    cmd->callback([o] {
        ParamSet params = load_case("localisation", o->c);
        for (int k = 0; k < 3; ++k)
            if (!o->aliases[k].empty())
                params.set_from_text(keys[k][1], o->aliases[k], keys[k][0]);
        const lab::LocalisationParams p = lab::localisation_params(params);
        if (o->c.check) {
            std::printf("localisation: the case is valid (--check: nothing run)\n");
            return;
        }
        use_threads(o->c.threads);
        print_localisation(lab::analyse_localisation(o->run, p));
    });
}

} // namespace dempnm::app
