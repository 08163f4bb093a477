#pragma once
// Particle size distributions: uniform in diameter between d_min and d_max (the paper's default,
// 11.7–34.5 µm, Liu et al. 2020), or a tabulated grading curve (diameter, % passing by mass) as
// geotechnical users give it, sampled so that the specimen's mass grading matches the curve.
#include "dempnm/core/rng.hpp"

#include <string>
#include <vector>

namespace dempnm::lab {

struct GradingPoint {
    double diameter;       ///< [m]
    double percent_passing; ///< by mass [%]
};

/// `n` diameters uniform by number in [d_min, d_max].
std::vector<double> sample_uniform_diameters(std::size_t n, double d_min, double d_max, Rng& rng);

/// Distributions given by a range [d_min, d_max] alone (specimen.grading):
/// - uniform_by_number: every diameter equally likely (the paper's reading of Liu et al. 2020;
///   by mass, percent passing (d⁴ − a⁴)/(b⁴ − a⁴)),
/// - uniform_by_mass: percent passing by mass linear in d, (d − a)/(b − a) (a straight sieve
///   curve on linear axes),
/// - log_uniform_by_mass: percent passing by mass linear in log d, ln(d/a)/ln(b/a) (a straight
///   line on the usual semi-logarithmic sieve plot).
enum class RangeGrading { uniform_by_number, uniform_by_mass, log_uniform_by_mass };
/// Parse a specimen.grading name; throws InputError naming the choices.
RangeGrading range_grading(const std::string& name);
std::string range_grading_name(RangeGrading g);
/// `n` diameters of distribution `g` on [d_min, d_max] (inverse transform of the number CDF).
std::vector<double> sample_range_grading(std::size_t n, RangeGrading g, double d_min, double d_max,
                                         Rng& rng);
/// The analytic percent passing by mass at d of distribution `g` on [d_min, d_max].
double range_grading_passing(RangeGrading g, double d_min, double d_max, double d);

/// `n` diameters whose mass distribution follows the curve (percent passing interpolated linearly
/// in log-diameter between the points; the points must increase in both columns, from 0 to 100 %).
/// Throws InputError for a malformed curve.
std::vector<double> sample_grading_curve(std::size_t n, const std::vector<GradingPoint>& curve,
                                         Rng& rng);

/// Realised grading of a set of diameters, by mass.
struct GradingFigures {
    double d10 = 0, d30 = 0, d50 = 0, d60 = 0; ///< [m]
    double uniformity = 0;                     ///< Cu = d60/d10
    double curvature = 0;                      ///< Cc = d30²/(d10 d60)
    double d_min = 0, d_max = 0;
};
GradingFigures grading_figures(std::vector<double> diameters);

/// Percent passing by mass at diameter d for a set of diameters.
double percent_passing(const std::vector<double>& diameters, double d);

} // namespace dempnm::lab
