#pragma once
// Does the triaxial specimen deform uniformly, or in a shear band (issue 17)? A critical-state
// figure from a localised specimen is the band's, not the material's.
//
// From two particle snapshots (a and b, matched by stable id):
// * every particle's local strain: the best-fit displacement gradient of its neighbours within a
//   radius R in snapshot a, G = (Σ Δu Δxᵀ)(Σ Δx Δxᵀ)⁻¹, ε = (G + Gᵀ)/2 (small strain of the
//   interval), reported as the shear invariant ε_q = sqrt(2/3 e:e) (e the deviator) and the
//   volumetric strain −tr ε (compression positive); a particle with fewer than 3/4 of the median
//   neighbour count (at a boundary, where the neighbourhood is one-sided and the fit biased) is
//   left out;
// * the band search: for every plane orientation (dip from the horizontal 0–85° in 2.5° steps,
//   azimuth every 10°) the particles are binned along the plane's normal and a window of
//   `window_diameters` mean diameters slides along it; the band is the window, over all
//   orientations, with the largest mean ε_q. Its contrast is that mean over the specimen's mean
//   ε_q. The same search on the ε_q values shuffled among the particles (positions kept) gives the
//   contrast that noise alone reaches: a pattern counts only if it beats every shuffle and the
//   threshold contrast.
// * pattern: "uniform" (no window beats the noise and the threshold), "bulging" (it does, but the
//   plane dips less than 30°: the middle of a barrelling specimen between the platens' dead
//   zones), "shear band" (it does, dipping 30° or more).
#include "dempnm/core/parameters.hpp"
#include "dempnm/core/types.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dempnm::lab {

struct ParticleFrame {
    double axial_strain = 0; ///< the test's ε_a at the snapshot
    std::vector<std::int64_t> id;
    std::vector<Vec3> x;
    std::vector<double> radius;
};

/// A particle snapshot of dempnm (vtk/particles_*.vtu: Points, id, radius).
ParticleFrame read_particle_frame(const std::filesystem::path& vtu, double axial_strain);

struct LocalStrainField {
    std::vector<std::int64_t> id;
    std::vector<Vec3> x;                   ///< positions in snapshot b
    std::vector<double> radius;            ///< [m]
    std::vector<double> shear;             ///< ε_q of the interval [-]
    std::vector<double> volumetric;        ///< −tr ε [-]
    std::vector<std::uint8_t> valid;       ///< 0: a boundary particle, or coplanar neighbours
    Mat3 specimen_gradient = Mat3::Zero(); ///< best fit of all particles
    double specimen_shear = 0, specimen_volumetric = 0;
    double mean_diameter = 0;
};

/// Local strains from a to b; `neighbour_radius` [m] (centre distance). Particles absent from
/// either snapshot are left out.
LocalStrainField local_strain(const ParticleFrame& a, const ParticleFrame& b,
                              double neighbour_radius);

struct BandParams {
    double window_diameters = 6.0;   ///< window width along the normal, in mean diameters
    int shuffles = 19;               ///< shuffled fields of the noise test (p ≈ 1/(shuffles + 1))
    double min_share = 0.05;         ///< a window holds at least this fraction of the particles
    double contrast_threshold = 1.5; ///< a pattern needs this contrast (and to beat the noise)
    double band_min_dip_deg = 30.0;  ///< a plane dipping less is "bulging", not a band
    std::uint64_t seed = 1;
};

struct BandSearch {
    double contrast = 0;                  ///< band mean ε_q / specimen mean ε_q
    double noise_mean = 0, noise_max = 0; ///< the same over the shuffled fields
    std::string pattern = "uniform";
    double dip_deg = 0;     ///< of the band plane from the horizontal
    double azimuth_deg = 0; ///< of the normal's horizontal part, from x
    Vec3 normal = Vec3::UnitZ();
    double offset = 0; ///< band centre along the normal from the centroid [m]
    double width = 0;  ///< [m]
    double share = 0;  ///< fraction of the particles inside
    double shear_inside = 0, shear_outside = 0;           ///< mean ε_q
    double volumetric_inside = 0, volumetric_outside = 0; ///< mean −tr ε
};

/// The band search on a field (only valid particles count).
BandSearch find_band(const LocalStrainField& f, const BandParams& p);

struct LocalisationInterval {
    std::string kind; ///< "interval", "whole" (first to last snapshot), "critical" (last window)
    double strain_from = 0, strain_to = 0;
    double specimen_shear = 0, specimen_volumetric = 0;
    double median_shear = 0, shear_cov = 0; ///< of the local ε_q
    BandSearch band;
};

struct LocalisationParams {
    double neighbour_diameters = 1.75; ///< R in mean diameters
    double critical_window = 0.05;     ///< the "critical" interval ends at the last snapshot
    BandParams band;
};

/// The case of `dempnm localisation`: localisation.radius (R), localisation.window (the band
/// width) and localisation.critical_window (localisation_case.cpp).
std::vector<ParamSpec> localisation_schema();
LocalisationParams localisation_params(const ParamSet& p);

/// Analyse a triaxial run folder: particles.pvd's snapshots, consecutive intervals, the whole
/// shear and the critical-state window. Writes localisation.csv, localisation.json (the whole shear
/// and the critical window), vtk/strain_*.vtu (local ε_q and
/// ε_v of each interval, on the later snapshot's positions) and strain.pvd, atomically.
std::vector<LocalisationInterval> analyse_localisation(const std::filesystem::path& run_dir,
                                                       const LocalisationParams& p);

} // namespace dempnm::lab
