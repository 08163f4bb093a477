// dempnm swrc [case.toml] --packing FILE --out DIR [--box ... | --cylinder ...] [--axis z]
//             [--suctions LIST | --events] [--imbibition] ...: the soil-water retention curve of a
// packing's pore network (issue 4). Command-line options override the case file.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/io/packing_csv.hpp"
#include "dempnm/lab/swrc.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace dempnm::app {
namespace {

struct SwrcOptions {
    std::string case_path, case_option;
    std::vector<std::string> sets;
    std::string packing, box, cylinder, axis, suctions, entry_pressure, air, water, out;
    bool events = false, imbibition = false, no_trapping = false, include_boundary = false;
    bool quiet = false, check = false;
    double surface_tension = std::numeric_limits<double>::quiet_NaN();
    double contact_angle = std::numeric_limits<double>::quiet_NaN();
    std::int64_t vtk_steps = -1;
    int threads = 0;
};

void run_swrc_command(const SwrcOptions& o) {
    if (!o.case_path.empty() && !o.case_option.empty())
        throw InputError("swrc: give the case file once (positional or --case), not both");
    const std::string case_path = o.case_path.empty() ? o.case_option : o.case_path;
    ParamSet params = load_case("swrc", case_path);
    // A packing named in the case file is relative to the case file's folder.
    if (!case_path.empty() && params.is_set("packing.file")) {
        const std::filesystem::path p = params.text("packing.file");
        if (p.is_relative())
            params.set_text(
                "packing.file",
                (std::filesystem::path(case_path).parent_path() / p).lexically_normal().string(),
                case_path);
    }
    apply_sets(params, o.sets); // after the case file's relative packing path is resolved
    if (!o.packing.empty())
        params.set_text("packing.file",
                        std::filesystem::absolute(o.packing).lexically_normal().string(),
                        "--packing");
    if (!o.box.empty())
        params.set_text("specimen.box", o.box, "--box");
    if (!o.cylinder.empty())
        params.set_text("specimen.cylinder", o.cylinder, "--cylinder");
    if (!o.box.empty() && params.is_set("specimen.cylinder") && o.cylinder.empty())
        params.set_text("specimen.cylinder", "", "--box");
    if (!o.cylinder.empty() && params.is_set("specimen.box") && o.box.empty())
        params.set_text("specimen.box", "", "--cylinder");
    if (!o.axis.empty())
        params.set_text("specimen.axis", o.axis, "--axis");
    if (o.events && !o.suctions.empty())
        throw InputError("swrc: --events and --suctions exclude each other");
    if (o.events) {
        params.set_text("path.mode", "events", "--events");
        params.set_text("path.suctions", "", "--events");
    }
    if (!o.suctions.empty()) {
        params.set_text("path.mode", "steps", "--suctions");
        params.set_text("path.suctions", o.suctions, "--suctions");
    }
    if (o.imbibition)
        params.set_flag("path.imbibition", true, "--imbibition");
    if (!o.entry_pressure.empty())
        params.set_text("network.entry_pressure", o.entry_pressure, "--entry-pressure");
    if (!std::isnan(o.surface_tension))
        params.set_number("fluid.surface_tension", o.surface_tension, "--surface-tension");
    if (!std::isnan(o.contact_angle))
        params.set_number("fluid.contact_angle_deg", o.contact_angle, "--contact-angle");
    if (!o.air.empty())
        params.set_text("reservoir.air", o.air, "--air");
    if (!o.water.empty())
        params.set_text("reservoir.water", o.water, "--water");
    if (o.no_trapping)
        params.set_flag("invasion.trapping", false, "--no-trapping");
    if (o.include_boundary)
        params.set_flag("saturation.include_boundary_pores", true, "--include-boundary-pores");
    if (o.vtk_steps >= 0)
        params.set_integer("output.vtk_steps", o.vtk_steps, "--vtk-steps");
    if (params.text("packing.file").empty())
        throw InputError("swrc: no packing; give --packing FILE.csv or packing.file in the case");

    const lab::SwrcSettings settings = lab::swrc_settings(params);
    if (o.check) { // validate the case, the command line and the packing, run nothing
        const io::Packing packing = io::read_packing_csv(params.text("packing.file"));
        std::printf("swrc: the case is valid, %zu spheres (--check: nothing run)\n",
                    packing.size());
        return;
    }
    if (o.out.empty())
        throw CLI::RequiredError("--out");
    const int threads = use_threads(o.threads);
    const std::filesystem::path dir = o.out;
    const io::Packing packing = io::read_packing_csv(params.text("packing.file"));
    start_run_folder(dir, params, "swrc", threads);
    if (!o.quiet)
        std::fprintf(stderr, "swrc: %zu spheres from %s\n", packing.size(),
                     params.text("packing.file").c_str());
    lab::SwrcResult r;
    try {
        r = lab::run_swrc(packing.centres, packing.radii, settings);
    } catch (const InputError& e) {
        throw InputError(params.text("packing.file") + ": " + e.what());
    }
    lab::write_swrc_results(r, settings, params, dir, packing.centres);
    if (!o.quiet) {
        const auto& a = r.analysis;
        std::fprintf(stderr,
                     "swrc: %zu pores, %zu throats (%zu boundary pores, %zu hidden spheres); "
                     "network %.3f s, invasion %.3f s\n",
                     r.network.pore_count(), r.network.throat_count(),
                     r.network.boundary_pore_count(), r.network.hidden_sphere_count,
                     r.timings.triangulation + r.timings.geometry, r.timings.invasion);
        std::fprintf(stderr,
                     "swrc: air entry %.4g kPa (tangent), S_r = 0.95 at %.4g kPa, residual S_r "
                     "%.3f at %.4g kPa; van Genuchten α = 1/(%.4g kPa), n = %.3f, R² = %.4f\n",
                     a.tangent.air_entry_suction / 1e3, a.suction_at_sr_095 / 1e3,
                     a.residual_saturation, a.tangent.residual_suction / 1e3,
                     a.van_genuchten.alpha > 0 ? 1e-3 / a.van_genuchten.alpha : 0.0,
                     a.van_genuchten.n, a.van_genuchten.r_squared);
        std::fprintf(stderr, "swrc: results in %s\n", dir.string().c_str());
    }
}

} // namespace

void register_swrc(CLI::App& app) {
    auto o = std::make_shared<SwrcOptions>();
    auto* cmd = app.add_subcommand(
        "swrc", "Soil-water retention curve of a packing's pore network (drainage/imbibition)");
    cmd->add_option("case", o->case_path, "Case file (TOML); see 'dempnm print-defaults swrc'");
    cmd->add_option("--case", o->case_option, "Case file (TOML), same as the positional argument");
    add_set_option(cmd, o->sets);
    cmd->add_option("--packing", o->packing, "Packing CSV (x,y,z,r in m)");
    cmd->add_option("--box", o->box, "Box walls xmin,ymin,zmin,xmax,ymax,zmax [m]");
    cmd->add_option("--cylinder", o->cylinder,
                    "Cylinder cx,cy,radius,min,max [m] (centre in the two axes after --axis)");
    cmd->add_option("--axis", o->axis, "Vertical axis x|y|z (top = its max)");
    cmd->add_option("--suctions", o->suctions, "Suction path [Pa], comma-separated, in order");
    cmd->add_flag("--events", o->events, "Exact event-driven primary drainage (the default)");
    cmd->add_flag("--imbibition", o->imbibition, "Wet back after drying");
    cmd->add_option("--entry-pressure", o->entry_pressure, "Entry pressure: msp | inscribed");
    cmd->add_option("--surface-tension", o->surface_tension, "Surface tension [N/m]");
    cmd->add_option("--contact-angle", o->contact_angle, "Contact angle [deg]");
    cmd->add_option("--air", o->air, "Air reservoir faces (top, bottom, sides, x_min, ...)");
    cmd->add_option("--water", o->water, "Water reservoir faces");
    cmd->add_flag("--no-trapping", o->no_trapping, "No trapping of water or air");
    cmd->add_flag("--include-boundary-pores", o->include_boundary,
                  "Count the boundary pores in the degree of saturation");
    cmd->add_option("--vtk-steps", o->vtk_steps, "ParaView files for at most N steps (0: none)");
    cmd->add_option("--threads", o->threads, "Threads (0: all cores)");
    cmd->add_option("--out", o->out, "Run folder (required unless --check)");
    cmd->add_flag("--quiet", o->quiet, "No progress output");
    cmd->add_flag("--check", o->check,
                  "Validate the case, the command line and the packing; run nothing");
    cmd->callback([o] { run_swrc_command(*o); });
}

} // namespace dempnm::app
