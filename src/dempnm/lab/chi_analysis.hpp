#pragma once
// The effective-stress parameter χ of Bishop's σ' = σ_net + χ s from suction-controlled triaxial
// tests (paper §4, model-brief §6), and Khalili & Khabbaz's (1998) power law χ = (s_e/s)^Ω.
// Pure functions of the tests' figures: no I/O, no simulation.
//
// Definitions used everywhere in dempnm (study outputs, report):
// - Air-entry suction s_e: the tangent construction on the primary drainage curve
//   (lab/swrc_analysis: the steepest tangent in (log10 s, S_r) meets S_r = 1).
// - χ from stresses: χ = (σ'_r − σ_net)/s, σ'_r the radial Love–Weber contact stress.
// - χ from strength (c' = 0): sin φ' = q/(q + 2σ3) of the s = 0 test at peak,
//   N_φ = (1 + sin φ')/(1 − sin φ'), χ = [q_peak/(N_φ − 1) − σ_net]/s.
// - The fit: least squares of ln χ = Ω ln(s_e/s) (through χ = 1 at s = s_e) over the ascending
//   part of the peak-strength–suction curve with s > s_e (detected: from s_e to the suction of the
//   largest peak strength), or over [min, max] given by the user.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace dempnm::lab {

/// χ = (σ'_r − σ_net)/s [-] from the radial contact stress σ'_r and the net confining stress
/// σ_net (both compression positive, Pa); NaN when s <= 0.
double chi_from_contact_stress(double contact_radial_stress, double net_confining_stress,
                               double suction);

/// Mobilised friction angle [rad] of a triaxial compression state with c' = 0:
/// sin φ' = (σ1 − σ3)/(σ1 + σ3) = q/(q + 2σ3).
double friction_angle(double deviator_stress, double confining_stress);

/// N_φ = (1 + sin φ)/(1 − sin φ) = σ'1/σ'3 at failure.
double flow_factor(double friction_angle_rad);

/// χ back-calculated from the peak deviator stress at suction s: σ'3 = q/(N_φ − 1) and
/// χ = (σ'3 − σ_net)/s; NaN when s <= 0 or N_φ <= 1.
double chi_from_strength(double peak_deviator_stress, double net_confining_stress, double suction,
                         double flow_factor);

/// χ = (s_e/s)^Ω for s >= s_e, 1 below (Khalili & Khabbaz 1998, Ω = 0.55).
double khalili_chi(double suction, double air_entry_suction, double omega = 0.55);

struct PowerLawFit {
    bool ok = false;
    double omega = 0.0;           ///< Ω [-]
    double omega_std_error = 0.0; ///< standard error of Ω (NaN with one point)
    double r2 = 0.0;              ///< 1 − SS_res/SS_tot of ln χ (NaN with fewer than two points)
    double min_suction = 0.0, max_suction = 0.0; ///< the range fitted [Pa]
    bool range_detected = true;                  ///< false when the user gave the range
    std::vector<std::size_t> used;               ///< indices of the points fitted
    std::string note;                            ///< why not ok, or what was left out
};

/// Least-squares Ω of ln χ = Ω ln(s_e/s) over the points with min_s <= s <= max_s, s > s_e and
/// χ > 0 (points with χ <= 0 or NaN are left out and named in `note`).
PowerLawFit fit_power_law(std::span<const double> suction, std::span<const double> chi,
                          double air_entry_suction, double min_s, double max_s);

/// Index of the largest value (the first of equals); npos when empty or all NaN.
std::size_t index_of_max(std::span<const double> values);

/// The ascending part of the strength–suction curve (suctions increasing): [s_e, suction of the
/// largest peak strength]; returns {min, max} [Pa].
std::pair<double, double> ascending_range(std::span<const double> suction,
                                          std::span<const double> peak_strength,
                                          double air_entry_suction);

/// The figures of one triaxial test of a study, as read from its summary.json.
struct StudyTestFigures {
    double suction = 0.0;              ///< [Pa]
    double degree_of_saturation = 1.0; ///< at the end of consolidation (NaN if dry)
    double peak_deviator_stress = 0.0, critical_deviator_stress = 0.0; ///< [Pa]
    double consolidation_contact_radial_stress = 0.0;                  ///< σ'_r [Pa]
    double peak_contact_radial_stress = 0.0, critical_contact_radial_stress = 0.0;
};

/// χ of each test and the study's figures.
struct StudyAnalysis {
    double net_confining_stress = 0.0;     ///< [Pa]
    double air_entry_suction = 0.0;        ///< [Pa]
    double saturated_friction_angle = 0.0; ///< φ' at peak of the s = 0 test [rad] (NaN if none)
    double flow_factor = 0.0;              ///< N_φ of it
    std::vector<double> chi_consolidation, chi_peak, chi_critical, chi_strength;
    double suction_of_max_peak_strength = 0.0, max_peak_strength = 0.0;
    PowerLawFit fit;
};

/// χ from the stresses and from the strength of every test (tests sorted by suction; the s = 0
/// test, when present, gives φ'), the suction of the largest peak strength and the power-law fit
/// (`fit_min`/`fit_max` <= 0: the ascending range detected).
StudyAnalysis analyse_study(std::span<const StudyTestFigures> tests, double net_confining_stress,
                            double air_entry_suction, double fit_min = 0.0, double fit_max = 0.0);

} // namespace dempnm::lab
