#pragma once
// The case-file keys of the capillary coupling ([coupling] section), shared by every command that
// puts water in a specimen (wet, triaxial, study).
#include "dempnm/core/parameters.hpp"
#include "dempnm/coupling/capillary.hpp"

#include <vector>

namespace dempnm::coupling {

std::vector<ParamSpec> coupling_schema();

/// The options of a parameter set holding coupling_schema() (the suction is left at 0: the
/// command sets it). Throws InputError for inconsistent choices.
CouplingOptions coupling_options(const ParamSet& p);

} // namespace dempnm::coupling
