#pragma once
// The DEM parameters of a case file ([contact], [wall_contact], [integrator], [neighbours]) and
// their application to a System. Defaults are the paper's Table 1.
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/system.hpp"

namespace dempnm::dem {

std::vector<ParamSpec> dem_schema();

/// Copy the DEM parameters of `p` into the System's parameter structs.
void apply_dem_parameters(const ParamSet& p, System& s);

/// The material density of the case [kg/m³].
double particle_density(const ParamSet& p);

} // namespace dempnm::dem
