// dempnm swrc [case.toml] --packing FILE --out DIR [--box ... | --cylinder ...] [--axis z]
//             [--suctions LIST | --events] [--imbibition] ...: the soil-water retention curve of a
// packing's pore network (issue 4, lab/swrc_run.hpp). The options override the case file.
#include "case_util.hpp"
#include "commands.hpp"
#include "dempnm/core/error.hpp"
#include "dempnm/io/packing_csv.hpp"
#include "dempnm/lab/swrc_run.hpp"

#include <cstdio>

namespace dempnm::app {
namespace {

struct SwrcOptions {
    CaseOptions c;
    std::string case_option, packing, suctions;
    std::string box, cylinder, axis, entry_pressure, surface_tension, contact_angle, air, water,
        vtk_steps; ///< text, typed by the schema (aliases below)
    bool events = false, imbibition = false, no_trapping = false, include_boundary = false;
};

struct Alias {
    std::string SwrcOptions::*value;
    const char *key, *option, *help;
};
using S = SwrcOptions;
const Alias aliases[] = {
    {&S::box, "specimen.box", "--box", "Box walls xmin,ymin,zmin,xmax,ymax,zmax [m]"},
    {&S::cylinder, "specimen.cylinder", "--cylinder", "Cylinder cx,cy,radius,min,max [m]"},
    {&S::axis, "specimen.axis", "--axis", "Vertical axis x|y|z (top = its max)"},
    {&S::entry_pressure, "network.entry_pressure", "--entry-pressure", "msp | inscribed"},
    {&S::surface_tension, "fluid.surface_tension", "--surface-tension", "Surface tension [N/m]"},
    {&S::contact_angle, "fluid.contact_angle_deg", "--contact-angle", "Contact angle [deg]"},
    {&S::air, "reservoir.air", "--air", "Air reservoir faces (top, bottom, sides, ...)"},
    {&S::water, "reservoir.water", "--water", "Water reservoir faces"},
    {&S::vtk_steps, "output.vtk_steps", "--vtk-steps", "ParaView files of N steps at most"}};

/// The case: the file, --set, then the options.
ParamSet swrc_case(const SwrcOptions& o) {
    if (!o.c.case_path.empty() && !o.case_option.empty())
        throw InputError("swrc: give the case file once (positional or --case), not both");
    const std::string case_path = o.c.case_path.empty() ? o.case_option : o.c.case_path;
    ParamSet params = load_case("swrc", case_path);
    lab::resolve_packing_path(params, case_path);
    apply_sets(params, o.c.sets); // after the case file's relative packing path is resolved
    if (!o.packing.empty())
        params.set_text("packing.file",
                        std::filesystem::absolute(o.packing).lexically_normal().string(),
                        "--packing");
    if (!o.box.empty() && o.cylinder.empty() && params.is_set("specimen.cylinder"))
        params.set_text("specimen.cylinder", "", "--box");
    if (!o.cylinder.empty() && o.box.empty() && params.is_set("specimen.box"))
        params.set_text("specimen.box", "", "--cylinder");
    lab::set_swrc_path(params, o.events, o.suctions);
    for (const auto& a : aliases)
        if (!(o.*a.value).empty())
            params.set_from_text(a.key, o.*a.value, a.option);
    if (o.imbibition)
        params.set_flag("path.imbibition", true, "--imbibition");
    if (o.no_trapping)
        params.set_flag("invasion.trapping", false, "--no-trapping");
    if (o.include_boundary)
        params.set_flag("saturation.include_boundary_pores", true, "--include-boundary-pores");
    return params;
}

void run_swrc_command(const SwrcOptions& o) {
    const ParamSet params = swrc_case(o);
    lab::check_swrc_case(params);
    if (o.c.check) { // validate the case, the command line and the packing, run nothing
        std::printf("swrc: the case is valid, %zu spheres (--check: nothing run)\n",
                    io::read_packing_csv(params.text("packing.file")).size());
        return;
    }
    lab::run_swrc_in_folder(params, required_out(o.c), use_threads(o.c.threads), o.c.quiet);
}

} // namespace

void register_swrc(CLI::App& app) {
    auto o = std::make_shared<SwrcOptions>();
    auto* cmd = app.add_subcommand(
        "swrc", "Soil-water retention curve of a packing's pore network (drainage/imbibition)");
    add_case_options(cmd, o->c, "swrc");
    add_run_options(cmd, o->c);
    cmd->add_option("--case", o->case_option, "Case file (TOML), same as the positional argument");
    cmd->add_option("--packing", o->packing, "Packing CSV (x,y,z,r in m)");
    cmd->add_option("--suctions", o->suctions, "Suction path [Pa], comma-separated, in order");
    for (const auto& a : aliases)
        cmd->add_option(a.option, (*o).*a.value, std::string(a.help) + " (" + a.key + ")");
    cmd->add_flag("--events", o->events, "Exact event-driven primary drainage (the default)");
    cmd->add_flag("--imbibition", o->imbibition, "Wet back after drying");
    cmd->add_flag("--no-trapping", o->no_trapping, "No trapping of water or air");
    cmd->add_flag("--include-boundary-pores", o->include_boundary,
                  "Count the boundary pores in the degree of saturation");
    cmd->callback([o] { run_swrc_command(*o); });
}

} // namespace dempnm::app
