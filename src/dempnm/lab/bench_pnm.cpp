// `dempnm bench pnm`: pore-network extraction and event-driven primary drainage
// (lab/bench.hpp).
#include "dempnm/core/error.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/io/packing_csv.hpp"
#include "dempnm/lab/bench.hpp"
#include "dempnm/lab/run_folder.hpp"
#include "dempnm/lab/swrc.hpp"
#include "dempnm/lab/swrc_test_packing.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <limits>

namespace dempnm::lab {
namespace {

// CPU time of the process (all threads) [s]: with the wall time it tells how much a run waited
// for a core on a loaded machine.
double process_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// A random dense packing of --generate spheres (swrc_test_packing.hpp); without --box or
/// --cylinder, its specimen becomes the settings' (the axis kept).
io::Packing generated_packing(const BenchPnmOptions& o, SwrcSettings& settings) {
    if (o.generate < 4)
        throw InputError("--generate " + std::to_string(o.generate) +
                         ", expected at least 4 spheres");
    TestPackingOptions g;
    g.count = static_cast<std::size_t>(o.generate);
    g.seed = static_cast<std::uint64_t>(o.seed);
    g.porosity = o.porosity;
    std::fprintf(stderr, "bench pnm: generating %lld spheres (d 11.7-34.5 um, n = %.3f)...\n",
                 static_cast<long long>(o.generate), o.porosity);
    const Timer t;
    const TestPacking tp = generate_test_packing(g);
    std::fprintf(stderr, "bench pnm: generated in %.1f s, largest overlap %.2e r\n", t.seconds(),
                 tp.max_overlap);
    io::Packing packing;
    packing.centres = tp.centres;
    packing.radii = tp.radii;
    if (o.box.empty() && o.cylinder.empty()) {
        const int axis = settings.specimen.axis;
        settings.specimen = tp.specimen;
        settings.specimen.axis = axis;
        settings.specimen_given = true;
    }
    return packing;
}

/// The whole event-driven primary drainage curve of `net` with trapping into `curve`; returns
/// the number of invasion events.
std::size_t drainage_curve(const pnm::PoreNetwork& net, const SwrcSettings& settings,
                           std::vector<SwrcPoint>& curve) {
    std::vector<std::uint8_t> counted;
    pnm::Invasion invasion(invasion_network(net, settings, counted), settings.trapping);
    std::vector<pnm::InvasionEvent> ev;
    invasion.drain_to(std::numeric_limits<double>::infinity(), &ev);
    double counted_volume = 0.0, total_volume = 0.0;
    for (std::size_t p = 0; p < net.pore_count(); ++p) {
        total_volume += net.pore_volume[p];
        if (counted[p])
            counted_volume += net.pore_volume[p];
    }
    double water = counted_volume, water_all = total_volume;
    std::size_t air = 0;
    curve.assign(1, SwrcPoint{});
    append_event_points(ev, true, net.pore_volume, counted, counted_volume, total_volume, water,
                        water_all, air, curve[0], curve);
    return ev.size();
}

} // namespace

std::string bench_pnm(const BenchPnmOptions& o, const ParamSet& base) {
    const int threads = use_threads(o.threads);
    if (o.repeat < 1)
        throw InputError("--repeat " + std::to_string(o.repeat) + ", expected >= 1");
    ParamSet params = base;
    params.set_text("specimen.axis", o.axis, "--axis");
    if (!o.box.empty())
        params.set_text("specimen.box", o.box, "--box");
    if (!o.cylinder.empty())
        params.set_text("specimen.cylinder", o.cylinder, "--cylinder");
    SwrcSettings settings = swrc_settings(params);

    const io::Packing packing =
        o.packing.empty() ? generated_packing(o, settings) : io::read_packing_csv(o.packing);
    const std::string source = o.packing.empty() ? "generated" : o.packing;
    if (!o.write_packing.empty())
        io::write_packing_csv(o.write_packing, packing);
    const pnm::Specimen specimen =
        settings.specimen_given
            ? settings.specimen
            : pnm::bounding_box(packing.centres, packing.radii, settings.specimen.axis);

    constexpr double inf = std::numeric_limits<double>::infinity();
    double best_network = inf, best_tri = inf, best_geo = inf, best_drain = inf;
    double best_network_cpu = inf, best_drain_cpu = inf;
    pnm::PoreNetwork net;
    std::vector<SwrcPoint> curve;
    std::size_t events = 0;
    for (int rep = 0; rep < o.repeat; ++rep) {
        const Timer t_net;
        const double cpu_net = process_cpu_seconds();
        net = pnm::build_pore_network(packing.centres, packing.radii, specimen, settings.network);
        const double t_network = t_net.seconds();
        best_network_cpu = std::min(best_network_cpu, process_cpu_seconds() - cpu_net);
        best_network = std::min(best_network, t_network);
        best_tri = std::min(best_tri, net.stats.triangulation_seconds);
        best_geo = std::min(best_geo, net.stats.geometry_seconds);

        // The whole event-driven primary drainage curve with trapping.
        const Timer t_drain;
        const double cpu_drain = process_cpu_seconds();
        events = drainage_curve(net, settings, curve);
        best_drain = std::min(best_drain, t_drain.seconds());
        best_drain_cpu = std::min(best_drain_cpu, process_cpu_seconds() - cpu_drain);
    }
    const SwrcAnalysis a = analyse_drying(curve, true);
    io::JsonObject j;
    j.add("bench", "pnm")
        .add("packing", source)
        .add("spheres", packing.size())
        .add("pores", net.pore_count())
        .add("throats", net.throat_count())
        .add("hidden_spheres", net.hidden_sphere_count)
        .add("boundary_pores", net.boundary_pore_count())
        .add("threads", threads)
        .add("repeat", o.repeat)
        .add("network_seconds", best_network)
        .add("triangulation_seconds", best_tri)
        .add("geometry_seconds", best_geo)
        .add("drainage_seconds", best_drain)
        .add("network_cpu_seconds", best_network_cpu)
        .add("drainage_cpu_seconds", best_drain_cpu)
        .add("drainage_events", events)
        .add("curve_points", curve.size())
        .add("packing_porosity", 1.0 - net.solid_volume / specimen.volume())
        .add("network_interior_porosity", net.porosity(true))
        .add("air_entry_suction_Pa", a.tangent.air_entry_suction)
        .add("suction_at_sr_0.95_Pa", a.suction_at_sr_095)
        .add("residual_saturation", a.residual_saturation)
        .add("residual_suction_Pa", a.tangent.residual_suction);
    return j.line();
}

} // namespace dempnm::lab
