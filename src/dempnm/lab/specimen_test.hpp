#pragma once
// What the tests on a prepared specimen share (the triaxial and the oedometer test): their run
// options, reading the specimen's folder, the strain it allows, the mass-weighted median
// diameter d50 of their inertial numbers, the solid volume of their void ratios, the grain
// density, and the split of the Love–Weber stress into the contacts' and the water's parts.
#include "dempnm/dem/system.hpp"

#include <filesystem>
#include <string>

namespace dempnm::lab {

class WaterCoupling; // lab/triaxial.hpp

/// What the command line gives a test besides its case file.
struct SpecimenTestRun {
    std::filesystem::path specimen_dir, out_dir;
    int threads = 1;
    bool quiet = false;
    bool has_suction = false;
    double suction = 0.0;
    std::string case_toml; ///< the resolved case, written to run.toml
    /// A folder that the tests of one specimen and one case share (a study's tests, which differ
    /// in their suction only; empty: none). The triaxial's dry consolidation (the membrane's
    /// seating and the unloading to sigma_3, before the water attaches) is read from it when it
    /// holds one made for `dry_key`, else run and written there.
    std::filesystem::path shared_consolidation;
    /// What the dry consolidation depends on (lab::dry_consolidation_key): the specimen and every
    /// case key outside [coupling]. Set with shared_consolidation.
    std::string dry_key;
};

/// The System of `dir`/specimen.checkpoint; InputError naming --specimen when there is none.
dem::System read_prepared_specimen(const std::filesystem::path& dir);
/// The largest axial strain a test may reach on `s`: its height must stay above 5 largest
/// diameters.
double largest_axial_strain(const dem::System& s);

/// Mass-weighted median diameter [m] (0 without particles).
double d50_of(const dem::ParticleStore& ps);
/// Σ 4/3 π r³ [m³].
double solid_volume_of(const dem::ParticleStore& ps);
/// The grain density of the first particle [kg/m³] (the specimens have one material).
double grain_density_of(const dem::ParticleStore& ps);

/// The specimen's stress from its particles, compression positive, axis z [Pa]: the contacts'
/// (the Love–Weber stress of the pairs and the walls, plus `boundary_moment` / volume where a
/// boundary the System does not hold pushes too, the membrane's Σ f ⊗ x; less the capillary
/// pairs' part) and the water's (WaterCoupling::water_stress; 0 when dry), each axial (zz) and
/// radial ((xx + yy)/2).
struct StressSplit {
    double contact_axial = 0, contact_radial = 0, water_axial = 0, water_radial = 0;
    double degree_of_saturation = 0; ///< 0 when dry
};
StressSplit split_stress(const dem::System& s, double volume, const WaterCoupling* water,
                         const Mat3* boundary_moment = nullptr);

} // namespace dempnm::lab
