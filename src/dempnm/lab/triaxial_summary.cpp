// The triaxial test's summary.json and the membrane's facets in its ParaView snapshots.
#include "dempnm/dem/linear_law.hpp"
#include "dempnm/dem/pair_kernel.hpp"
#include "dempnm/lab/triaxial_experiment.hpp"

#include <cmath>
#include <cstdio>

namespace dempnm::lab::detail {

io::JsonObject Triaxial::summary(double seconds) const {
    const TriaxialFigures f = triaxial_figures(st_.rows, p_.critical_window, p_.peak_window);
    const auto& c = st_.consolidation;
    io::JsonObject peak, crit, cons, mem;
    peak.add("deviator_stress_Pa", f.peak.deviator_stress)
        .add("axial_strain", f.peak.axial_strain)
        .add("friction_angle_deg", f.peak_friction_deg)
        .add("contact_radial_stress_Pa", f.peak.contact_radial_stress)
        .add("volumetric_strain", f.peak.volumetric_strain)
        .add("void_ratio", f.peak.void_ratio)
        .add("window_axial_strain", p_.peak_window)
        .add("window_rows", f.peak_rows)
        .add("raw_deviator_stress_Pa", f.raw_peak.deviator_stress)
        .add("raw_axial_strain", f.raw_peak.axial_strain);
    crit.add("deviator_stress_Pa", f.critical.deviator_stress)
        .add("friction_angle_deg", f.critical_friction_deg)
        .add("void_ratio", f.critical.void_ratio)
        .add("contact_radial_stress_Pa", f.critical.contact_radial_stress)
        .add("mean_stress_Pa", f.critical.mean_stress)
        .add("window_axial_strain", p_.critical_window);
    const double s = water_ ? water_->suction() : 0.0;
    cons.add("void_ratio", c.void_ratio)
        .add("contact_radial_stress_Pa", c.contact_radial_stress)
        .add("contact_axial_stress_Pa", c.contact_axial_stress)
        .add("capillary_radial_stress_Pa", c.capillary_radial_stress)
        .add("capillary_axial_stress_Pa", c.capillary_axial_stress)
        .add("axial_stress_Pa", c.axial_stress)
        .add("radial_stress_Pa", c.radial_stress)
        .add("steps", st_.consolidation_steps)
        .add("equilibrium_reached", st_.equilibrium_reached > 0.5)
        .add("unbalanced_force_ratio", st_.consolidation_ufr)
        .add("wall_seconds", st_.consolidation_seconds)
        .add("height_m", st_.h0)
        .add("membrane_seating_stress_Pa", st_.seating_stress)
        .add("membrane_seating_steps", static_cast<std::int64_t>(st_.seating_steps))
        .add("membrane_seating_equilibrium_reached", st_.seating_reached > 0.5)
        .add("membrane_seating_void_ratio", st_.seating_void_ratio)
        .add("volume_m3", st_.v0)
        .add("dry_part_wall_seconds", st_.dry_seconds)
        .add("stress_partition_error", stress_partition_error(c));
    // The seating and the unloading: read from a shared folder (the path), or run here (null).
    if (st_.dry_from.empty())
        cons.add_null("dry_part_from");
    else
        cons.add("dry_part_from", st_.dry_from);
    io::JsonObject j;
    j.add("preset", p_.preset);
    if (p_.preset == "paper") {
        std::string diff;
        for (const auto& d : paper_differences_)
            diff += (diff.empty() ? "" : "; ") + d;
        io::JsonObject paper;
        paper.add("specimen_matches_paper", paper_differences_.empty())
            .add("specimen_differences", diff);
        j.add("paper_preset", paper);
    }
    j.add("damping_reference", p_.damping_reference);
    add_resumed_from_step(j);
    j.add("lateral_boundary", p_.lateral_boundary);
    if (run_.has_suction) {
        j.add("suction_Pa", run_.suction);
        cons.add("degree_of_saturation", c.degree_of_saturation);
        cons.add("mean_beta", st_.consolidation_mean_beta);
        if (s > 0.0)
            cons.add("chi", (c.contact_radial_stress - c.radial_stress) / s);
        else
            cons.add_null("chi");
        // Axial χ likewise (the platens' net stress): Terzaghi at saturation gives 1 on both.
        if (s > 0.0)
            cons.add("chi_axial", (c.contact_axial_stress - c.axial_stress) / s);
        else
            cons.add_null("chi_axial");
    } else {
        j.add_null("suction_Pa");
        cons.add_null("degree_of_saturation");
        cons.add_null("mean_beta");
        cons.add_null("chi");
        cons.add_null("chi_axial");
    }
    const std::int64_t shear_steps = s_.step_count - st_.shear_start_step;
    j.add("confining_stress_Pa", p_.confining_stress)
        .add("axial_strain_target", p_.axial_strain_target)
        .add("peak", peak)
        .add("critical", crit)
        .add("max_dilatancy", f.max_dilatancy)
        .add("final_volumetric_strain", st_.rows.empty() ? 0.0 : st_.rows.back().volumetric_strain)
        // Found outside the membrane at any rebuild or on the fail-safe cylinder (a rebuild wraps
        // the surface around them again), and outside it now (lost for good).
        .add("escaped_particles", membrane() ? membrane_.escaped_particles() : std::size_t{0})
        .add("particles_outside_at_end",
             membrane() ? membrane_.particles_outside().size() : std::size_t{0})
        .add("steps", s_.step_count - st_.shear_start_step + st_.consolidation_steps)
        .add("shear_steps", shear_steps)
        .add("shear_start_step", st_.shear_start_step)
        .add("inertial_number",
             st_.strain_rate * st_.d50 *
                 std::sqrt(st_.density * s_.integrator.density_scale / p_.confining_stress))
        .add("strain_rate_per_s", st_.strain_rate)
        .add("shear_local_damping", s_.integrator.local_damping)
        .add("stiffness_scale", p_.stiffness_scale)
        // κ = kn/(σ3 d50) of two d50 spheres, with the (scaled) modulus of the test
        .add("stiffness_number", s_.contact.normal_stiffness(0.5 * st_.d50, 0.5 * st_.d50) /
                                     (p_.confining_stress * st_.d50))
        .add("d50_m", st_.d50)
        .add("timestep_s", s_.dt)
        .add("consolidation", cons)
        .add("wall_seconds", seconds)
        .add("threads", run_.threads)
        .add("pair_kernel", dem::pair_kernel_name(dem::active_pair_kernel()))
        .add("particles", s_.particles.size());
    io::JsonObject phases;
    const auto& ph = s_.phase_seconds;
    phases.add("neighbours", ph.neighbours)
        .add("contacts", ph.contacts)
        .add("hooks", ph.hooks)
        .add("integrate", ph.integrate);
    j.add("phase_seconds_this_process", phases);
    if (membrane()) {
        const auto g = membrane_.geometry();
        mem.add("rebuilds", membrane_.rebuilds())
            .add("vertices", membrane_.vertex_count())
            .add("facets", membrane_.facet_count())
            .add("open_edges", membrane_.open_edges())
            .add("max_open_edges", membrane_.max_open_edges())
            .add("area_m2", g.area)
            .add("offset_m", g.offset)
            .add("pressure_Pa", membrane_.pressure())
            .add("fluid_tension_Pa", membrane_.fluid_tension())
            .add("fluid_gain", membrane_.fluid_gain())
            // The amplitude of the pull's first harmonic at the mean radius
            // (Membrane::balance_fluid_resultant): |g| · 2 V / A.
            .add("fluid_pull_harmonic_Pa",
                 std::hypot(membrane_.fluid_gradient()[0], membrane_.fluid_gradient()[1]) *
                     (g.area > 0.0 ? 2.0 * g.volume / g.area : 0.0))
            .add("exerted_fraction", membrane_.exerted_fraction())
            .add("rebuild_interval", p_.membrane.rebuild_interval)
            .add("rebuild_displacement", p_.membrane.rebuild_displacement);
        j.add("membrane", mem);
    }
    if (water_) {
        io::JsonObject w;
        water_->report(w);
        // The pore water's pull on the boundary at the end of the test [Pa] (pore pressure;
        // 0 otherwise): the platens', and the mantle's, taken by the mould or the membrane.
        io::JsonObject pull;
        pull.add("bottom", s_.planes[SpecimenBoundary::bottom].fluid_tension)
            .add("top", s_.planes[SpecimenBoundary::top].fluid_tension)
            .add("lateral", membrane()             ? membrane_.fluid_tension()
                            : s_.cylinders.empty() ? 0.0
                                                   : s_.cylinders[0].fluid_tension);
        w.add("fluid_tension_Pa", pull);
        j.add("water", w);
    }
    return j;
}

void Triaxial::snapshot_extra(double strain) {
    if (!membrane())
        return;
    io::VtkMesh mesh;
    std::vector<double> kind;
    for (const auto& poly : membrane_.facet_polygons()) {
        const auto first = static_cast<std::int64_t>(mesh.points.size());
        for (const Vec3& x : poly)
            mesh.points.push_back(x);
        if (poly.size() == 3)
            mesh.add_cell(io::vtk_triangle, {first, first + 1, first + 2});
        else
            mesh.add_cell(io::vtk_quad, {first, first + 1, first + 2, first + 3});
        kind.push_back(poly.size() == 3 ? 0.0 : 1.0);
    }
    mesh.cell_data.push_back(io::scalar_array("strip", kind));
    char name[64];
    std::snprintf(name, sizeof name, "vtk/membrane_%06zu.vtp", membrane_series_.size());
    io::write_vtp(run_.out_dir / name, mesh);
    membrane_series_.add(strain, name);
}

} // namespace dempnm::lab::detail
