// dempnm localisation --run DIR: is a triaxial run's deformation uniform, bulging or in a shear
// band (lab/localisation.hpp)? Reads the run's particle snapshots; writes localisation.csv,
// localisation.json and the local strain fields (strain.pvd) into the run folder. `dempnm
// triaxial` runs it at the end of every test; this command reruns it, e.g. with other settings.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/lab/localisation.hpp"

#include <cmath>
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
        std::string run;
        lab::LocalisationParams p;
        int threads = 0;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "localisation", "Local strain and shear-band search of a triaxial run's snapshots");
    cmd->add_option("--run", o->run, "a 'dempnm triaxial' run folder (required)")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--radius", o->p.neighbour_diameters,
                    "neighbourhood radius of the local strain, in mean diameters")
        ->check(CLI::Range(1.0, 10.0))
        ->capture_default_str();
    cmd->add_option("--window", o->p.band.window_diameters,
                    "band width searched, in mean diameters")
        ->check(CLI::Range(1.0, 100.0))
        ->capture_default_str();
    cmd->add_option("--critical-window", o->p.critical_window,
                    "axial strain of the last interval (the critical-state window)")
        ->check(CLI::Range(1e-4, 1.0))
        ->capture_default_str();
    cmd->add_option("--threads", o->threads, "OpenMP threads (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    cmd->callback([o] {
        use_threads(o->threads);
        print_localisation(lab::analyse_localisation(o->run, o->p));
    });
}

} // namespace dempnm::app
