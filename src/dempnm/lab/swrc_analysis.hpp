#pragma once
// Analysis of a soil-water retention curve (degree of saturation S_r against suction s): the
// air-entry and residual suctions by the tangent construction on a log-suction axis, the suction at
// a given S_r, and a van Genuchten (1980) fit. Pure functions of the curve's points.
#include <span>

namespace dempnm::lab {

// S_r = S_res + (1 − S_res) [1 + (α s)^n]^(−m), m = 1 − 1/n (van Genuchten 1980, Mualem's m).
double van_genuchten(double suction, double alpha, double n, double residual);

struct VanGenuchtenFit {
    double alpha = 0.0;    ///< [1/Pa]
    double n = 0.0;        ///< [-], > 1
    double residual = 0.0; ///< S_res [-]
    double r_squared = 0.0;
    bool ok = false;
};

/// Least-squares fit of van Genuchten's curve to (s, S_r) points with s > 0 (Levenberg–Marquardt on
/// ln α, ln(n − 1) and S_res ∈ [0, min S_r], several starts). Curves with more than 200 points
/// (event-driven staircases) are resampled at 200 log-spaced suctions first, so that every decade
/// weighs the same. R² = 1 − SS_res/SS_tot over the points fitted.
VanGenuchtenFit fit_van_genuchten(std::span<const double> suction,
                                  std::span<const double> saturation);

struct TangentConstruction {
    double air_entry_suction = 0.0;  ///< steepest tangent meets S_r = saturated [Pa]
    double residual_suction = 0.0;   ///< steepest tangent meets S_r = residual [Pa]
    double inflection_suction = 0.0; ///< where the slope is steepest [Pa]
    double slope = 0.0;              ///< dS_r / dlog10 s there (< 0)
    bool ok = false;
};

/// Tangent construction on a drying curve (suctions increasing, s > 0): the curve is taken as
/// piecewise linear in (log10 s, S_r) through its points, its slope measured over ±0.05 decade on
/// a fine grid, and the steepest tangent intersected with the horizontal lines S_r = `saturated`
/// (air entry) and S_r = `residual` (residual suction).
TangentConstruction tangent_construction(std::span<const double> suction,
                                         std::span<const double> saturation, double saturated,
                                         double residual);

/// Smallest suction at which the drying curve reaches S_r ≤ target; NaN if it never does. A
/// `staircase` (event-driven curve: each point is the state right after a jump) gives the suction
/// of the jump itself; otherwise (pressure steps) the crossing is interpolated linearly in log10 s.
double suction_at_saturation(std::span<const double> suction, std::span<const double> saturation,
                             double target, bool staircase);

} // namespace dempnm::lab
