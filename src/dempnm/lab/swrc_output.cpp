// Output files of the SWRC test (docs/pnm.md, "Files"): swrc.csv, summary.json, pores.csv,
// throats.csv and the ParaView series pores.pvd / throats.pvd.
#include "dempnm/core/timer.hpp"
#include "dempnm/io/atomic_file.hpp"
#include "dempnm/io/dem_output.hpp"
#include "dempnm/io/json.hpp"
#include "dempnm/io/vtk.hpp"
#include "dempnm/lab/swrc.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace dempnm::lab {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// Numbers for CSV: 10 significant digits; ∞ as "inf", NaN as an empty cell.
std::string num(double v) {
    if (std::isnan(v))
        return "";
    if (std::isinf(v))
        return v > 0 ? "inf" : "-inf";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

double finite_or_nan(double v) {
    return std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN();
}

std::string face_list(std::uint8_t bits) {
    std::string out;
    for (int b = 0; b < 7; ++b)
        if (bits & (1u << b)) {
            if (!out.empty())
                out += '+';
            out += pnm::face_name(b);
        }
    return out.empty() ? "none" : out;
}

void write_curve(const std::filesystem::path& path, const std::vector<SwrcPoint>& curve) {
    io::AtomicFile f(path);
    auto& o = f.stream();
    o << "suction_Pa,degree_of_saturation,branch,cycle,step,degree_of_saturation_all_pores,"
         "air_pores\n";
    for (const auto& p : curve)
        o << num(p.suction) << ',' << num(p.degree_of_saturation) << ','
          << (p.drying ? "drying" : "wetting") << ',' << p.cycle << ',' << p.step << ','
          << num(p.degree_of_saturation_all) << ',' << p.air_pores << '\n';
    f.commit();
}

void write_pores(const std::filesystem::path& path, const SwrcResult& r) {
    const auto& n = r.network;
    io::AtomicFile f(path);
    auto& o = f.stream();
    o << "pore,vertex_0,vertex_1,vertex_2,vertex_3,centre_x_m,centre_y_m,centre_z_m,volume_m3,"
         "region_volume_m3,inscribed_radius_m,boundary,counted,air_reservoir,water_reservoir,"
         "state,drainage_suction_Pa,entry_throat\n";
    for (std::size_t p = 0; p < n.pore_count(); ++p) {
        o << p;
        for (Index v : n.pore_vertices[p])
            o << ',' << v;
        const Vec3& c = n.pore_centre[p];
        o << ',' << num(c.x()) << ',' << num(c.y()) << ',' << num(c.z()) << ','
          << num(n.pore_volume[p]) << ',' << num(n.pore_region_volume[p]) << ','
          << num(n.pore_inscribed_radius[p]) << ',' << int(n.pore_boundary[p]) << ','
          << int(r.counted[p]) << ',' << int(r.invasion.air_reservoir[p]) << ','
          << int(r.invasion.water_reservoir[p]) << ',' << pnm::to_string(r.final_pores[p]) << ','
          << num(r.pore_drainage_suction[p]) << ',' << r.pore_entry_throat[p] << '\n';
    }
    f.commit();
}

void write_throats(const std::filesystem::path& path, const SwrcResult& r) {
    const auto& n = r.network;
    io::AtomicFile f(path);
    auto& o = f.stream();
    o << "throat,pore_0,pore_1,vertex_0,vertex_1,vertex_2,area_m2,void_area_m2,"
         "inscribed_radius_m,equivalent_radius_m,msp_radius_m,entry_pressure_Pa,invaded\n";
    for (std::size_t t = 0; t < n.throat_count(); ++t) {
        o << t << ',' << n.throat_pores[t][0] << ',' << n.throat_pores[t][1];
        for (Index v : n.throat_vertices[t])
            o << ',' << v;
        o << ',' << num(n.throat_area[t]) << ',' << num(n.throat_void_area[t]) << ','
          << num(n.throat_inscribed_radius[t]) << ',' << num(n.throat_equivalent_radius[t]) << ','
          << num(n.throat_msp_radius[t]) << ',' << num(n.throat_entry_pressure[t]) << ','
          << int(r.final_throats_invaded[t]) << '\n';
    }
    f.commit();
}

io::VtkMesh throat_mesh(const pnm::PoreNetwork& n) {
    io::VtkMesh m;
    m.points = n.pore_centre;
    for (std::size_t t = 0; t < n.throat_count(); ++t)
        m.add_cell(io::vtk_line, {n.throat_pores[t][0], n.throat_pores[t][1]});
    return m;
}

void write_series(const std::filesystem::path& out, const SwrcResult& r,
                  std::span<const Vec3> centres) {
    if (r.snapshots.empty())
        return;
    const auto& n = r.network;
    io::ensure_directory(out / "pores");
    io::ensure_directory(out / "throats");
    io::VtkMesh pores = io::pore_mesh(n, centres);
    io::VtkMesh throats = throat_mesh(n);
    bool increasing = true;
    for (std::size_t k = 1; k < r.snapshots.size(); ++k)
        increasing = increasing && r.snapshots[k].suction > r.snapshots[k - 1].suction;
    io::PvdSeries pore_series(out / "pores.pvd"), throat_series(out / "throats.pvd");
    const std::size_t np = n.pore_count(), nt = n.throat_count();
    std::vector<double> boundary(np), counted(np), drained(np), entry(nt), water_res(np),
        air_res(np);
    for (std::size_t p = 0; p < np; ++p) {
        boundary[p] = n.pore_boundary[p];
        counted[p] = r.counted[p];
        air_res[p] = r.invasion.air_reservoir[p];
        water_res[p] = r.invasion.water_reservoir[p];
    }
    for (std::size_t t = 0; t < nt; ++t)
        entry[t] = finite_or_nan(n.throat_entry_pressure[t]);
    for (std::size_t k = 0; k < r.snapshots.size(); ++k) {
        const auto& s = r.snapshots[k];
        std::vector<double> phase(np), saturation(np), trapped(np), drainage(np);
        for (std::size_t p = 0; p < np; ++p) {
            phase[p] = static_cast<double>(s.pores[p]);
            saturation[p] = pnm::holds_water(s.pores[p]) ? 1.0 : 0.0;
            trapped[p] = s.pores[p] == pnm::PoreState::trapped_water ||
                                 s.pores[p] == pnm::PoreState::trapped_air
                             ? 1.0
                             : 0.0;
        }
        pores.cell_data = {io::scalar_array("phase", phase),
                           io::scalar_array("saturation", saturation),
                           io::scalar_array("trapped", trapped),
                           io::scalar_array("pore_volume", n.pore_volume),
                           io::scalar_array("inscribed_radius", n.pore_inscribed_radius),
                           io::scalar_array("boundary", boundary),
                           io::scalar_array("counted", counted),
                           io::scalar_array("air_reservoir", air_res),
                           io::scalar_array("water_reservoir", water_res)};
        std::vector<double> invaded(nt), water(nt);
        for (std::size_t t = 0; t < nt; ++t) {
            invaded[t] = s.throats_invaded[t];
            water[t] = 1.0 - invaded[t];
        }
        throats.cell_data = {io::scalar_array("msp_radius", n.throat_msp_radius),
                             io::scalar_array("inscribed_radius", n.throat_inscribed_radius),
                             io::scalar_array("equivalent_radius", n.throat_equivalent_radius),
                             io::scalar_array("entry_pressure", entry),
                             io::scalar_array("invaded", invaded),
                             io::scalar_array("water", water)};
        char name[64];
        std::snprintf(name, sizeof name, "pores_%04zu.vtu", k);
        io::write_vtu(out / "pores" / name, pores);
        const double time = increasing ? s.suction : static_cast<double>(k);
        pore_series.add(time, std::filesystem::path("pores") / name);
        std::snprintf(name, sizeof name, "throats_%04zu.vtu", k);
        io::write_vtu(out / "throats" / name, throats);
        throat_series.add(time, std::filesystem::path("throats") / name);
    }
}

io::JsonObject summary(const SwrcResult& r, const SwrcSettings& s, const ParamSet& params,
                       double output_seconds) {
    const auto& n = r.network;
    io::JsonObject j;
    j.add("command", "swrc");
    j.add("packing", params.text("packing.file"));
    io::JsonObject spec;
    spec.add("shape", n.specimen.shape == pnm::SpecimenShape::box ? "box" : "cylinder");
    spec.add("given", s.specimen_given);
    spec.add("axis", std::string(1, "xyz"[n.specimen.axis]));
    if (n.specimen.shape == pnm::SpecimenShape::box) {
        spec.add("box_min_m", std::vector<double>{n.specimen.box_min.x(), n.specimen.box_min.y(),
                                                  n.specimen.box_min.z()});
        spec.add("box_max_m", std::vector<double>{n.specimen.box_max.x(), n.specimen.box_max.y(),
                                                  n.specimen.box_max.z()});
    } else {
        spec.add("centre_m", std::vector<double>{n.specimen.centre[0], n.specimen.centre[1]});
        spec.add("radius_m", n.specimen.radius);
        spec.add("axial_range_m", std::vector<double>{n.specimen.axial_min, n.specimen.axial_max});
    }
    spec.add("volume_m3", n.specimen.volume());
    j.add("specimen", spec);

    std::size_t air_res = 0, water_res = 0, counted = 0;
    for (std::size_t p = 0; p < n.pore_count(); ++p) {
        air_res += r.invasion.air_reservoir[p];
        water_res += r.invasion.water_reservoir[p];
        counted += r.counted[p];
    }
    io::JsonObject counts;
    counts.add("spheres", n.sphere_count);
    counts.add("hidden_spheres", n.hidden_sphere_count);
    counts.add("pores", n.pore_count());
    counts.add("throats", n.throat_count());
    counts.add("boundary_pores", n.boundary_pore_count());
    counts.add("counted_pores", counted);
    counts.add("air_reservoir_pores", air_res);
    counts.add("water_reservoir_pores", water_res);
    counts.add("closed_throats", n.stats.closed_throats);
    counts.add("dropped_cells", n.stats.dropped_cells);
    counts.add("protruding_spheres", n.stats.protruding_spheres);
    counts.add("clamped_pores", n.stats.clamped_pores);
    j.add("counts", counts);

    io::JsonObject por;
    const double packing = 1.0 - n.solid_volume / n.specimen.volume();
    const double network = n.porosity(false), interior = n.porosity(true);
    por.add("packing", packing);
    por.add("packing_void_ratio", packing / (1.0 - packing));
    por.add("network", network);
    por.add("network_void_ratio", network / (1.0 - network));
    por.add("network_interior", interior);
    por.add("network_interior_void_ratio", interior / (1.0 - interior));
    double region = 0.0;
    for (double v : n.pore_region_volume)
        region += v;
    por.add("network_volume_m3", region);
    por.add("clamped_volume_m3", n.stats.clamped_volume);
    j.add("porosity", por);

    io::JsonObject entry;
    entry.add("method", params.text("network.entry_pressure"));
    entry.add("surface_tension_N_per_m", s.network.surface_tension);
    entry.add("contact_angle_deg", s.network.contact_angle * 180.0 / pi);
    std::vector<double> pe;
    for (std::size_t t = 0; t < n.throat_count(); ++t)
        if (r.counted[n.throat_pores[t][0]] && r.counted[n.throat_pores[t][1]] &&
            std::isfinite(n.throat_entry_pressure[t]))
            pe.push_back(n.throat_entry_pressure[t]);
    std::sort(pe.begin(), pe.end());
    if (!pe.empty()) {
        entry.add("counted_throats", pe.size());
        entry.add("min_Pa", pe.front());
        entry.add("p10_Pa", pe[pe.size() / 10]);
        entry.add("median_Pa", pe[pe.size() / 2]);
        entry.add("p90_Pa", pe[pe.size() * 9 / 10]);
        entry.add("max_Pa", pe.back());
    }
    j.add("entry_pressure", entry);

    io::JsonObject res;
    res.add("air", face_list(s.air_faces));
    res.add("water", face_list(s.water_faces));
    res.add("trapping", s.trapping);
    res.add("include_boundary_pores", s.include_boundary_pores);
    j.add("reservoirs", res);

    const auto& a = r.analysis;
    io::JsonObject dry;
    dry.add("points", static_cast<std::int64_t>(
                          std::count_if(r.curve.begin(), r.curve.end(), [](const SwrcPoint& p) {
                              return p.drying && p.cycle == 1;
                          })));
    dry.add("air_entry_suction_Pa", a.tangent.ok ? a.tangent.air_entry_suction : nan);
    dry.add("suction_at_sr_0.95_Pa", a.suction_at_sr_095);
    dry.add("inflection_suction_Pa", a.tangent.ok ? a.tangent.inflection_suction : nan);
    dry.add("steepest_slope_per_decade", a.tangent.slope);
    dry.add("residual_saturation", a.residual_saturation);
    dry.add("residual_suction_Pa", a.tangent.ok ? a.tangent.residual_suction : nan);
    dry.add("max_suction_Pa", a.max_drying_suction);
    io::JsonObject vg;
    vg.add("alpha_per_Pa", a.van_genuchten.alpha);
    vg.add("air_entry_1_over_alpha_Pa",
           a.van_genuchten.alpha > 0 ? 1.0 / a.van_genuchten.alpha : nan);
    vg.add("n", a.van_genuchten.n);
    vg.add("m", a.van_genuchten.n > 0 ? 1.0 - 1.0 / a.van_genuchten.n : nan);
    vg.add("residual_saturation", a.van_genuchten.residual);
    vg.add("r_squared", a.van_genuchten.r_squared);
    dry.add("van_genuchten", vg);
    j.add("drying", dry);

    io::JsonObject fin;
    std::array<std::size_t, 4> by_state{};
    for (auto st : r.final_pores)
        ++by_state[static_cast<int>(st)];
    fin.add("suction_Pa", r.curve.empty() ? 0.0 : r.curve.back().suction);
    fin.add("degree_of_saturation", r.curve.empty() ? 1.0 : r.curve.back().degree_of_saturation);
    fin.add("water_pores", by_state[0]);
    fin.add("trapped_water_pores", by_state[1]);
    fin.add("air_pores", by_state[2]);
    fin.add("trapped_air_pores", by_state[3]);
    j.add("final_state", fin);

    io::JsonObject vtk;
    std::vector<double> vs;
    for (const auto& snap : r.snapshots)
        vs.push_back(snap.suction);
    vtk.add("suctions_Pa", vs);
    j.add("paraview", vtk);

    io::JsonObject t;
    t.add("triangulation_s", r.timings.triangulation);
    t.add("geometry_s", r.timings.geometry);
    t.add("invasion_s", r.timings.invasion);
    t.add("snapshots_s", r.timings.snapshots);
    t.add("analysis_s", r.timings.analysis);
    t.add("output_s", output_seconds);
    t.add("total_s", r.timings.total + output_seconds);
    j.add("timing", t);
    return j;
}

} // namespace

void write_swrc_results(const SwrcResult& r, const SwrcSettings& s, const ParamSet& params,
                        const std::filesystem::path& out, std::span<const Vec3> centres) {
    const Timer timer;
    io::ensure_directory(out);
    write_curve(out / "swrc.csv", r.curve);
    write_pores(out / "pores.csv", r);
    write_throats(out / "throats.csv", r);
    write_series(out, r, centres);
    io::write_text_file(out / "summary.json",
                        summary(r, s, params, timer.seconds()).pretty() + "\n");
}

} // namespace dempnm::lab
