#pragma once
// `dempnm wet` as a function (issue 9): the suction-controlled isotropic state of a prepared
// specimen (lab/wetting.hpp) written into a run folder:
//   DIR/summary.json          suction_Pa, degree_of_saturation, chi, void_ratio, the tensors ...
//   DIR/curves/wetting.csv    one row per chunk of steps of each relaxation
//   DIR/wetted.checkpoint     the wetted specimen (with the coupling state)
//   DIR/particles.pvd, contacts.pvd, walls.pvd, pores.vtu   ParaView
// The run is built in DIR.partial and renamed to DIR when complete.
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/system.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace dempnm::lab {

/// The case of `dempnm wet`: the wetting and the water coupling.
std::vector<ParamSpec> wet_schema();

/// Validate a wet case beyond its schema (the wetting and the coupling options); throws
/// InputError.
void check_wet_case(const ParamSet& params);

/// The specimen of a `dempnm prepare` run folder (its specimen.checkpoint), checked to have a
/// mould and platens; throws InputError naming `option` and the folder.
dem::System load_wet_specimen(const std::filesystem::path& folder, const std::string& option);

struct WetRun {
    std::filesystem::path specimen, out;
    int threads = 1;
    bool quiet = false;
};

/// Wet `specimen` (from run.specimen) as the case says into run.out; returns the one-line JSON
/// result (suction, S_r, model, χ, e, wall time).
std::string run_wet(const ParamSet& params, dem::System specimen, const WetRun& run);

} // namespace dempnm::lab
