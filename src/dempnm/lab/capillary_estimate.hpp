#pragma once
// The capillary stress of a specimen at rest against suction, without a DEM run (issue 11's
// sensitivity): drain the specimen's pore network to s (the coupling's own drainage, with or
// without trapping), give each contact F = s π r_min² β_c (the coupling's own rule) and sum the
// forces over the specimen (Love–Weber). Under the paper's force law the isotropic part of the
// capillary stress follows s · β̄(s); where it is largest is where the model puts the largest
// strength gain, before any shear. The estimate is cheap (one network build per point), so the
// choices the paper leaves open (model-brief §8 D1, D2, D11, D12) can be compared on the same
// packing: that comparison is the table this file makes.
#include "dempnm/coupling/capillary.hpp"
#include "dempnm/dem/system.hpp"

#include <string>
#include <vector>

namespace dempnm::lab {

/// One point of the estimate.
struct CapillaryPoint {
    double suction = 0.0;              ///< s [Pa]
    double degree_of_saturation = 1.0; ///< S_r of the drained network (interior pores)
    double mean_beta = 1.0;            ///< β̄ over the particles
    double radial_stress = 0.0; ///< capillary stress σ_cap,r = −(σ_xx + σ_yy)/2 [Pa], ≥ 0
    double mean_stress = 0.0;   ///< −tr(σ_cap)/3 [Pa]
    double chi = 0.0;           ///< σ_cap,r / s (NaN at s = 0)
};

/// The estimate at each suction for one set of coupling options, on a copy of `specimen` (a
/// prepared specimen in its mould: planes[0], planes[1] and cylinders[0]). Each point builds and
/// drains the network from saturation, sets the forces and evaluates them in one step of the
/// engine (so the contact set and the force law are exactly those of the DEM).
std::vector<CapillaryPoint> estimate_capillary_stress(const dem::System& specimen,
                                                      coupling::CouplingOptions options,
                                                      const std::vector<double>& suctions);

/// A choice of the model to compare: a name (for tables) and its options.
struct CouplingVariant {
    std::string name;        ///< e.g. "trapping off"
    std::string description; ///< what changes against the case
    coupling::CouplingOptions options;
};

/// The case's options and, one choice changed at a time: the other entry-pressure rule, trapping
/// flipped, the force on near pairs (gap fraction 0.1) or on contacts only, every other β rule and
/// every other throat radius in β.
std::vector<CouplingVariant> coupling_variants(const coupling::CouplingOptions& base);

/// What one curve says.
struct CapillaryCurveFigures {
    /// The first local maximum of σ_cap,r (the drop at the air entry follows it): s, σ_cap,r and
    /// S_r there; the last point when σ_cap,r never falls.
    double suction_of_first_max = 0.0, first_max_radial_stress = 0.0, saturation_at_first_max = 1.0;
    double suction_of_max = 0.0;        ///< s at the largest σ_cap,r of the whole curve [Pa]
    double max_radial_stress = 0.0;     ///< that largest σ_cap,r [Pa]
    double saturation_at_max = 1.0;     ///< S_r there
    double chi_near_saturation = 0.0;   ///< χ at the smallest s > 0 of the curve
    double suction_near_saturation = 0; ///< that s [Pa]
    double radial_stress_at_last = 0.0; ///< σ_cap,r at the largest s (after the fall) [Pa]
};
/// Figures of a curve (points in ascending suction). Throws InputError for an empty curve.
CapillaryCurveFigures capillary_curve_figures(const std::vector<CapillaryPoint>& curve);

/// The suction grid of the estimate: `points` values evenly spaced on [0, max_suction], the
/// study's suctions merged in; ascending, without duplicates.
std::vector<double> estimate_suctions(double max_suction, int points,
                                      const std::vector<double>& extra);

} // namespace dempnm::lab
