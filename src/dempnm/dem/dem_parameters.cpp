#include "dempnm/dem/dem_parameters.hpp"

namespace dempnm::dem {

std::vector<ParamSpec> dem_schema() {
    return {
        number_param("material.density", "kg/m^3", 2710.0, 1.0, 1e5, "particle density"),
        number_param("contact.youngs_modulus", "Pa", 70e9, 1e3, 1e13,
                     "effective modulus E* of the deformability method, kn = pi r_min^2 E*/(r1+r2)"),
        number_param("contact.stiffness_ratio", "-", 1.5, 0.1, 100.0, "kn/ks of particle contacts"),
        number_param("contact.friction", "-", 0.5, 0.0, 10.0, "Coulomb friction coefficient"),
        number_param("wall_contact.normal_stiffness", "N/m", 1e6, 1.0, 1e12,
                     "normal stiffness of particle-wall contacts"),
        number_param("wall_contact.stiffness_ratio", "-", 1.5, 0.1, 100.0,
                     "kn/ks of particle-wall contacts"),
        number_param("wall_contact.friction", "-", 0.0, 0.0, 10.0,
                     "friction of particle-wall contacts (frictionless platens)"),
        number_param("integrator.local_damping", "-", 0.7, 0.0, 0.99, "Cundall local damping"),
        number_param("integrator.density_scale", "-", 1.0, 1e-3, 1e12,
                     "inertial mass = true mass x this (quasi-static runs)"),
        number_param("integrator.timestep_safety", "-", 0.8, 0.01, 1.0,
                     "fraction of the critical timestep"),
        number_param("integrator.fixed_timestep", "s", 0.0, 0.0, 1.0,
                     "fixed timestep; 0 = automatic critical timestep"),
        number_param("neighbours.skin", "m", 0.0, 0.0, 1.0,
                     "Verlet skin; 0 = 0.3 x the smallest radius"),
        integer_param("neighbours.resort_interval", 20, 0, 1000000,
                      "re-sort particles in space every this many Verlet rebuilds (0 = never)"),
    };
}

double particle_density(const ParamSet& p) { return p.number("material.density"); }

void apply_dem_parameters(const ParamSet& p, System& s) {
    s.contact.youngs_modulus = p.number("contact.youngs_modulus");
    s.contact.stiffness_ratio = p.number("contact.stiffness_ratio");
    s.contact.friction = p.number("contact.friction");
    s.wall_contact.normal_stiffness = p.number("wall_contact.normal_stiffness");
    s.wall_contact.stiffness_ratio = p.number("wall_contact.stiffness_ratio");
    s.wall_contact.friction = p.number("wall_contact.friction");
    s.integrator.local_damping = p.number("integrator.local_damping");
    s.integrator.density_scale = p.number("integrator.density_scale");
    s.integrator.timestep_safety = p.number("integrator.timestep_safety");
    s.integrator.fixed_timestep = p.number("integrator.fixed_timestep");
    s.neighbours.skin = p.number("neighbours.skin");
    s.neighbours.resort_interval = static_cast<int>(p.integer("neighbours.resort_interval"));
    s.list_valid = false;
}

} // namespace dempnm::dem
