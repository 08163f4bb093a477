#include "dempnm/lab/swrc.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/core/timer.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace dempnm::lab {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string::npos)
        return {};
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<std::string> split(const std::string& text, const std::string& separators) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : text) {
        if (separators.find(c) != std::string::npos) {
            out.push_back(trim(cur));
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(trim(cur));
    return out;
}

int parse_axis(const std::string& a) {
    return a == "x" ? 0 : a == "y" ? 1 : 2;
}

} // namespace

std::vector<ParamSpec> swrc_schema() {
    return {
        text_param("packing.file", "", {},
                   "packing CSV with columns x,y,z,r in m (relative to the case file)"),
        number_list_param("specimen.box", "m", {}, -1e9, 1e9, 0, 6,
                          "box walls [xmin, ymin, zmin, xmax, ymax, zmax]; empty: the spheres' "
                          "bounding box (with specimen.cylinder empty too)"),
        number_list_param("specimen.cylinder", "m", {}, -1e9, 1e9, 0, 5,
                          "cylinder [cx, cy, radius, min, max]: centre in the two axes after "
                          "specimen.axis (cyclic), radius, extent along the axis; platens are "
                          "walls, the lateral surface is the packing's own"),
        text_param("specimen.axis", "z", {"x", "y", "z"},
                   "vertical axis: the top platen is at its max, the bottom at its min"),
        number_param("specimen.lateral_alpha", "-", 2.0, 0.1, 1000.0,
                     "cylinder: largest orthogonal-sphere radius of a pore kept at the lateral "
                     "surface, times the largest sphere radius"),
        number_param("fluid.surface_tension", "N/m", 0.0728, 1e-4, 1.0,
                     "surface tension γ (water at 20 °C)"),
        number_param("fluid.contact_angle_deg", "deg", 0.0, 0.0, 89.0,
                     "contact angle θ (MS-P needs 0)"),
        text_param("network.entry_pressure", "msp", {"msp", "inscribed"},
                   "throat entry pressure: msp = Mayer–Stowe–Princen γ/r_MSP, inscribed = "
                   "2γcosθ/r_ins"),
        text_param("reservoir.air", "top", {},
                   "faces open to air: top, bottom, sides, x_min..z_max, none, joined by '+'"),
        text_param("reservoir.water", "bottom", {},
                   "faces through which water drains: top, bottom, sides, x_min..z_max, none"),
        bool_param("invasion.trapping", true,
                   "water (air) cut off from its reservoir is trapped and stays"),
        number_param(
            "invasion.pore_body_factor", "-", 1.0, 0.1, 10.0,
            "f in the pore-body threshold f γ cosθ / R_b (1: YADE, 2: spherical meniscus)"),
        bool_param("invasion.drainage_pore_body_check", false,
                   "drainage also needs s >= f γ cosθ / R_b of the pore entered (YADE)"),
        bool_param("saturation.include_boundary_pores", false,
                   "count the pores touching a wall or the lateral surface in S_r"),
        text_param("path.mode", "events", {"events", "steps"},
                   "events: exact staircase of the primary drainage; steps: the suctions listed"),
        number_list_param("path.suctions", "Pa", {}, 0.0, 1e9, 0, 0,
                          "steps mode: suctions in the order applied (any path)"),
        bool_param("path.imbibition", false,
                   "wet back after drying (events: event by event to s = 0; steps: through the "
                   "list reversed, then s = 0)"),
        integer_param("output.vtk_steps", 10, 0, 100000,
                      "ParaView files for at most this many suction steps (0: none)"),
    };
}

std::uint8_t parse_faces(const std::string& text, int axis, const std::string& key) {
    unsigned bits = 0;
    for (const auto& tok : split(text, "+,")) {
        if (tok == "top")
            bits |= 1u << pnm::top_wall(axis);
        else if (tok == "bottom")
            bits |= 1u << pnm::bottom_wall(axis);
        else if (tok == "sides" || tok == "lateral")
            bits |= pnm::side_faces(axis);
        else if (tok == "none")
            continue;
        else {
            bool found = false;
            for (int w = 0; w < pnm::wall_count; ++w)
                if (tok == pnm::face_name(w)) {
                    bits |= 1u << w;
                    found = true;
                }
            if (!found)
                throw InputError(key + ": '" + tok + "' in '" + text +
                                 "', expected top, bottom, sides, x_min, x_max, y_min, y_max, "
                                 "z_min, z_max or none, joined by '+'");
        }
    }
    return static_cast<std::uint8_t>(bits);
}

SwrcSettings swrc_settings(const ParamSet& p) {
    SwrcSettings s;
    s.packing_file = p.text("packing.file");
    const int axis = parse_axis(p.text("specimen.axis"));
    s.specimen.axis = axis;
    const std::string box = p.value_toml("specimen.box"), cyl = p.value_toml("specimen.cylinder");
    if (!p.numbers("specimen.box").empty() && !p.numbers("specimen.cylinder").empty())
        throw InputError("specimen.box and specimen.cylinder are both set; give one of them");
    if (!p.numbers("specimen.box").empty()) {
        const auto& v = p.numbers("specimen.box");
        if (v.size() != 6)
            throw InputError("specimen.box: '" + box + "' has " + std::to_string(v.size()) +
                             " numbers, expected 6: xmin,ymin,zmin,xmax,ymax,zmax");
        s.specimen.shape = pnm::SpecimenShape::box;
        s.specimen.box_min = Vec3(v[0], v[1], v[2]);
        s.specimen.box_max = Vec3(v[3], v[4], v[5]);
        if (!((s.specimen.box_max - s.specimen.box_min).minCoeff() > 0.0))
            throw InputError("specimen.box: '" + box + "', expected min < max on every axis");
        s.specimen_given = true;
    }
    if (!p.numbers("specimen.cylinder").empty()) {
        const auto& v = p.numbers("specimen.cylinder");
        if (v.size() != 5)
            throw InputError("specimen.cylinder: '" + cyl + "' has " + std::to_string(v.size()) +
                             " numbers, expected 5: cx,cy,radius,min,max");
        if (!(v[2] > 0.0) || !(v[4] > v[3]))
            throw InputError("specimen.cylinder: '" + cyl + "', expected radius > 0 and min < max");
        s.specimen.shape = pnm::SpecimenShape::cylinder;
        s.specimen.centre = {v[0], v[1]};
        s.specimen.radius = v[2];
        s.specimen.axial_min = v[3];
        s.specimen.axial_max = v[4];
        s.specimen_given = true;
    }
    s.network.surface_tension = p.number("fluid.surface_tension");
    s.network.contact_angle = p.number("fluid.contact_angle_deg") * pi / 180.0;
    s.network.entry_pressure = p.text("network.entry_pressure") == "inscribed"
                                   ? pnm::EntryPressureMethod::inscribed
                                   : pnm::EntryPressureMethod::msp;
    if (s.network.entry_pressure == pnm::EntryPressureMethod::msp && s.network.contact_angle != 0.0)
        throw InputError(
            "fluid.contact_angle_deg = " + std::to_string(p.number("fluid.contact_angle_deg")) +
            ": the MS-P entry pressure is implemented for θ = 0 only; set "
            "network.entry_pressure = \"inscribed\" for θ > 0");
    s.network.lateral_alpha = p.number("specimen.lateral_alpha");
    s.air_faces = parse_faces(p.text("reservoir.air"), axis, "reservoir.air");
    s.water_faces = parse_faces(p.text("reservoir.water"), axis, "reservoir.water");
    if (s.air_faces == 0)
        throw InputError("reservoir.air = '" + p.text("reservoir.air") +
                         "': the air reservoir needs at least one face");
    if (s.air_faces & s.water_faces)
        throw InputError("reservoir.air = '" + p.text("reservoir.air") +
                         "' and reservoir.water = '" + p.text("reservoir.water") +
                         "' share a face");
    s.trapping = p.flag("invasion.trapping");
    if (s.trapping && s.water_faces == 0)
        throw InputError("reservoir.water = 'none' with invasion.trapping = true: all the water "
                         "would be trapped from the start; give a water face or turn trapping off");
    s.pore_body_factor = p.number("invasion.pore_body_factor");
    s.drainage_pore_body_check = p.flag("invasion.drainage_pore_body_check");
    s.include_boundary_pores = p.flag("saturation.include_boundary_pores");
    s.events = p.text("path.mode") == "events";
    s.suctions = p.numbers("path.suctions");
    for (double v : s.suctions)
        if (v < 0.0)
            throw InputError("path.suctions: " + std::to_string(v) + " Pa, expected suctions >= 0");
    if (s.events && !s.suctions.empty())
        throw InputError("path.suctions is set but path.mode = \"events\"; set path.mode = "
                         "\"steps\" to apply the listed suctions");
    if (!s.events && s.suctions.empty())
        throw InputError("path.mode = \"steps\" needs path.suctions (e.g. [5e3, 10e3, 20e3])");
    s.imbibition = p.flag("path.imbibition");
    s.vtk_steps = static_cast<int>(p.integer("output.vtk_steps"));
    return s;
}

pnm::InvasionNetwork invasion_network(const pnm::PoreNetwork& net, const SwrcSettings& s,
                                      std::vector<std::uint8_t>& counted) {
    pnm::InvasionNetwork in;
    const std::size_t np = net.pore_count();
    in.pore_count = np;
    in.throat_pores = net.throat_pores;
    in.throat_entry_pressure = net.throat_entry_pressure;
    in.air_reservoir.assign(np, 0);
    in.water_reservoir.assign(np, 0);
    in.pore_imbibition_pressure.assign(np, inf);
    counted.assign(np, 1);
    const double body =
        s.pore_body_factor * s.network.surface_tension * std::cos(s.network.contact_angle);
    for (std::size_t p = 0; p < np; ++p) {
        in.air_reservoir[p] = (net.pore_boundary[p] & s.air_faces) ? 1 : 0;
        in.water_reservoir[p] = (net.pore_boundary[p] & s.water_faces) ? 1 : 0;
        const double rb = net.pore_inscribed_radius[p];
        in.pore_imbibition_pressure[p] = rb > 0.0 ? body / rb : inf;
        if (!s.include_boundary_pores && net.pore_boundary[p])
            counted[p] = 0;
    }
    if (s.drainage_pore_body_check)
        in.pore_drainage_pressure = in.pore_imbibition_pressure;
    // Water cannot re-enter a pore body at a suction where air could enter it again through one of
    // its throats: P_imb ≤ min P_e over the pore's throats (else flat pores would flip-flop).
    for (std::size_t t = 0; t < net.throat_count(); ++t)
        for (Index p : net.throat_pores[t])
            in.pore_imbibition_pressure[p] =
                std::min(in.pore_imbibition_pressure[p], net.throat_entry_pressure[t]);
    if (std::count(in.air_reservoir.begin(), in.air_reservoir.end(), 1) == 0)
        throw InputError("swrc: no pore touches the air reservoir's faces (reservoir.air)");
    return in;
}

bool same_suction(double a, double b) {
    return std::abs(a - b) <= same_suction_tolerance * std::max(std::abs(a), std::abs(b));
}

void append_event_points(std::span<const pnm::InvasionEvent> events, bool drying,
                         std::span<const double> volume, std::span<const std::uint8_t> counted,
                         double counted_volume, double total_volume, double& water,
                         double& water_all, std::size_t& air_pores, SwrcPoint start,
                         std::vector<SwrcPoint>& curve) {
    const double sign = drying ? -1.0 : 1.0;
    std::size_t step = start.step;
    for (std::size_t k = 0; k < events.size(); ++k) {
        const auto& e = events[k];
        const double v = volume[e.pore];
        water_all += sign * v;
        if (counted[e.pore])
            water += sign * v;
        air_pores = drying ? air_pores + 1 : air_pores - 1;
        if (k + 1 < events.size() && same_suction(events[k + 1].suction, e.suction))
            continue;
        if (!curve.empty() && same_suction(curve.back().suction, e.suction) &&
            curve.back().drying == drying) {
            // Same suction as the point before (e.g. the reservoir pores at s = 0+, or entry
            // pressures of throats that differ only by rounding): update it.
            curve.back().degree_of_saturation = counted_volume > 0.0 ? water / counted_volume : 1.0;
            curve.back().degree_of_saturation_all =
                total_volume > 0.0 ? water_all / total_volume : 1.0;
            curve.back().air_pores = air_pores;
            continue;
        }
        SwrcPoint pt = start;
        pt.suction = e.suction;
        pt.degree_of_saturation = counted_volume > 0.0 ? water / counted_volume : 1.0;
        pt.degree_of_saturation_all = total_volume > 0.0 ? water_all / total_volume : 1.0;
        pt.step = ++step;
        pt.air_pores = air_pores;
        curve.push_back(pt);
    }
}

SwrcAnalysis analyse_drying(std::span<const SwrcPoint> curve, bool staircase) {
    SwrcAnalysis a;
    std::vector<double> s, sr;
    for (const auto& p : curve) {
        if (!p.drying || p.cycle != 1)
            break;
        s.push_back(p.suction);
        sr.push_back(p.degree_of_saturation);
    }
    if (s.empty())
        return a;
    a.residual_saturation = sr.back();
    a.max_drying_suction = s.back();
    a.suction_at_sr_095 = suction_at_saturation(s, sr, 0.95, staircase);
    a.tangent = tangent_construction(s, sr, sr.front(), a.residual_saturation);
    a.van_genuchten = fit_van_genuchten(s, sr);
    return a;
}

SwrcResult run_swrc(std::span<const Vec3> centres, std::span<const double> radii,
                    const SwrcSettings& settings) {
    const Timer total;
    SwrcResult r;
    const pnm::Specimen specimen = settings.specimen_given
                                       ? settings.specimen
                                       : pnm::bounding_box(centres, radii, settings.specimen.axis);
    r.network = pnm::build_pore_network(centres, radii, specimen, settings.network);
    r.timings.triangulation = r.network.stats.triangulation_seconds;
    r.timings.geometry = r.network.stats.geometry_seconds;
    r.invasion = invasion_network(r.network, settings, r.counted);

    Timer timer;
    const auto& volume = r.network.pore_volume;
    double counted_volume = 0.0, total_volume = 0.0;
    for (std::size_t p = 0; p < volume.size(); ++p) {
        total_volume += volume[p];
        if (r.counted[p])
            counted_volume += volume[p];
    }
    pnm::Invasion invasion(r.invasion, settings.trapping);
    const auto point_now = [&](double s, bool drying, int cycle, std::size_t step) {
        const auto st = invasion.pore_state();
        SwrcPoint pt;
        pt.suction = s;
        pt.drying = drying;
        pt.cycle = cycle;
        pt.step = step;
        pt.degree_of_saturation = pnm::degree_of_saturation(st, volume, r.counted);
        pt.degree_of_saturation_all = pnm::degree_of_saturation(st, volume, {});
        pt.air_pores = static_cast<std::size_t>(
            std::count_if(st.begin(), st.end(), [](auto x) { return !pnm::holds_water(x); }));
        return pt;
    };
    r.curve.push_back(point_now(0.0, true, 1, 0));
    std::vector<double> snapshot_suctions;
    std::vector<bool> snapshot_drying;
    if (settings.events) {
        std::vector<pnm::InvasionEvent> events;
        invasion.drain_to(inf, &events);
        double water = r.curve[0].degree_of_saturation * counted_volume;
        double water_all = r.curve[0].degree_of_saturation_all * total_volume;
        std::size_t air = r.curve[0].air_pores;
        append_event_points(events, true, volume, r.counted, counted_volume, total_volume, water,
                            water_all, air, r.curve[0], r.curve);
        const double s_last = invasion.suction();
        if (settings.imbibition) {
            std::vector<pnm::InvasionEvent> wet;
            invasion.imbibe_to(0.0, &wet);
            SwrcPoint start = r.curve.back();
            start.drying = false;
            append_event_points(wet, false, volume, r.counted, counted_volume, total_volume, water,
                                water_all, air, start, r.curve);
        }
        // ParaView samples: at S_r levels spread evenly along each branch (the suction of the
        // first point reaching each level).
        const int n_dry = settings.imbibition ? (settings.vtk_steps + 1) / 2 : settings.vtk_steps;
        const int n_wet = settings.vtk_steps - n_dry;
        const auto sample = [&](bool drying, int n) {
            std::vector<const SwrcPoint*> branch;
            for (const auto& p : r.curve)
                if (p.drying == drying && (drying || p.suction < s_last))
                    branch.push_back(&p);
            if (branch.empty() || n <= 0)
                return;
            const double from = branch.front()->degree_of_saturation;
            const double to = branch.back()->degree_of_saturation;
            for (int k = 1; k <= n; ++k) {
                const double level = from + (to - from) * k / n;
                const SwrcPoint* hit = branch.back();
                for (const SwrcPoint* p : branch)
                    if (drying ? p->degree_of_saturation <= level
                               : p->degree_of_saturation >= level) {
                        hit = p;
                        break;
                    }
                if (!snapshot_suctions.empty() && snapshot_drying.back() == drying &&
                    snapshot_suctions.back() == hit->suction)
                    continue;
                snapshot_suctions.push_back(hit->suction);
                snapshot_drying.push_back(drying);
            }
        };
        sample(true, n_dry);
        if (settings.imbibition)
            sample(false, n_wet);
    } else {
        std::vector<double> path = settings.suctions;
        if (settings.imbibition) {
            for (auto it = settings.suctions.rbegin() + 1; it != settings.suctions.rend(); ++it)
                path.push_back(*it);
            path.push_back(0.0);
        }
        bool drying = true;
        int cycle = 1;
        double previous = 0.0;
        for (std::size_t k = 0; k < path.size(); ++k) {
            const double s = path[k];
            if (s > previous && !drying) {
                drying = true;
                ++cycle;
            } else if (s < previous) {
                drying = false;
            }
            invasion.apply_suction(s);
            r.curve.push_back(point_now(s, drying, cycle, k + 1));
            previous = s;
        }
        // ParaView samples: at most vtk_steps of the steps, evenly spread, the last included.
        const std::size_t n = path.size();
        const std::size_t m =
            std::min<std::size_t>(n, static_cast<std::size_t>(settings.vtk_steps));
        for (std::size_t k = 0; k < m; ++k) {
            const std::size_t idx = m == 1 ? n - 1 : (k * (n - 1)) / (m - 1);
            snapshot_suctions.push_back(path[idx]);
            snapshot_drying.push_back(r.curve[idx + 1].drying);
        }
    }
    r.final_pores.assign(invasion.pore_state().begin(), invasion.pore_state().end());
    r.final_throats_invaded.assign(invasion.throat_invaded().begin(),
                                   invasion.throat_invaded().end());
    r.pore_drainage_suction.assign(invasion.pore_drainage_suction().begin(),
                                   invasion.pore_drainage_suction().end());
    r.pore_entry_throat.assign(invasion.pore_entry_throat().begin(),
                               invasion.pore_entry_throat().end());
    r.timings.invasion = timer.seconds();

    // Snapshots: replay the path at the sampled suctions with the same (exact) algorithm, so the
    // states are those of the curve at these suctions.
    timer.reset();
    if (!snapshot_suctions.empty()) {
        pnm::Invasion replay(r.invasion, settings.trapping);
        for (std::size_t k = 0; k < snapshot_suctions.size(); ++k) {
            replay.apply_suction(snapshot_suctions[k]);
            SwrcSnapshot snap;
            snap.suction = snapshot_suctions[k];
            snap.drying = snapshot_drying[k];
            snap.pores.assign(replay.pore_state().begin(), replay.pore_state().end());
            snap.throats_invaded.assign(replay.throat_invaded().begin(),
                                        replay.throat_invaded().end());
            snap.degree_of_saturation = pnm::degree_of_saturation(snap.pores, volume, r.counted);
            r.snapshots.push_back(std::move(snap));
        }
    }
    r.timings.snapshots = timer.seconds();
    timer.reset();
    r.analysis = analyse_drying(r.curve, settings.events);
    r.timings.analysis = timer.seconds();
    r.timings.total = total.seconds();
    return r;
}

} // namespace dempnm::lab
