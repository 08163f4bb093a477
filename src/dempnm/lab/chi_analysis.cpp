#include "dempnm/lab/chi_analysis.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace dempnm::lab {
namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
}

double chi_from_contact_stress(double contact_radial_stress, double net_confining_stress,
                               double suction) {
    if (!(suction > 0.0))
        return nan;
    return (contact_radial_stress - net_confining_stress) / suction;
}

double friction_angle(double q, double sigma3) {
    if (!(q + 2.0 * sigma3 > 0.0))
        return nan;
    return std::asin(q / (q + 2.0 * sigma3));
}

double flow_factor(double phi) {
    const double s = std::sin(phi);
    return (1.0 + s) / (1.0 - s);
}

double chi_from_strength(double q_peak, double net_confining_stress, double suction, double n_phi) {
    if (!(suction > 0.0) || !(n_phi > 1.0))
        return nan;
    return (q_peak / (n_phi - 1.0) - net_confining_stress) / suction;
}

double khalili_chi(double suction, double air_entry_suction, double omega) {
    if (suction <= air_entry_suction)
        return 1.0;
    return std::pow(air_entry_suction / suction, omega);
}

PowerLawFit fit_power_law(std::span<const double> suction, std::span<const double> chi, double s_e,
                          double min_s, double max_s) {
    PowerLawFit f;
    f.min_suction = min_s;
    f.max_suction = max_s;
    if (!(s_e > 0.0)) {
        f.note = "no air-entry suction";
        return f;
    }
    std::vector<double> x, y;
    for (std::size_t i = 0; i < suction.size() && i < chi.size(); ++i) {
        const double s = suction[i];
        if (!(s >= min_s && s <= max_s && s > s_e))
            continue;
        if (!(chi[i] > 0.0)) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "%sχ = %.3g at s = %.4g kPa left out (not > 0)",
                          f.note.empty() ? "" : "; ", chi[i], s / 1e3);
            f.note += buf;
            continue;
        }
        x.push_back(std::log(s_e / s));
        y.push_back(std::log(chi[i]));
        f.used.push_back(i);
    }
    const std::size_t n = x.size();
    if (n == 0) {
        f.note += (f.note.empty() ? "" : "; ") + std::string("no point with s > s_e in the range");
        return f;
    }
    double sxx = 0.0, sxy = 0.0, ymean = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        sxx += x[i] * x[i];
        sxy += x[i] * y[i];
        ymean += y[i];
    }
    ymean /= static_cast<double>(n);
    f.omega = sxy / sxx;
    double ss_res = 0.0, ss_tot = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double r = y[i] - f.omega * x[i];
        ss_res += r * r;
        ss_tot += (y[i] - ymean) * (y[i] - ymean);
    }
    f.omega_std_error = n > 1 ? std::sqrt(ss_res / static_cast<double>(n - 1) / sxx) : nan;
    // R² of the fitted line about the mean of ln χ; with identical ln χ (SS_tot = 0) an exact fit
    // counts as 1.
    f.r2 = n < 2 ? nan : ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : (ss_res == 0.0 ? 1.0 : 0.0);
    f.ok = true;
    return f;
}

std::size_t index_of_max(std::span<const double> v) {
    std::size_t best = static_cast<std::size_t>(-1);
    for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isnan(v[i]) && (best == static_cast<std::size_t>(-1) || v[i] > v[best]))
            best = i;
    return best;
}

std::pair<double, double> ascending_range(std::span<const double> suction,
                                          std::span<const double> peak, double s_e) {
    const std::size_t k = index_of_max(peak);
    if (k == static_cast<std::size_t>(-1))
        return {s_e, s_e};
    return {s_e, suction[k]};
}

StudyAnalysis analyse_study(std::span<const StudyTestFigures> tests, double sigma_net, double s_e,
                            double fit_min, double fit_max) {
    StudyAnalysis a;
    a.net_confining_stress = sigma_net;
    a.air_entry_suction = s_e;
    a.saturated_friction_angle = nan;
    a.flow_factor = nan;
    std::vector<double> s, q;
    for (const auto& t : tests) {
        s.push_back(t.suction);
        q.push_back(t.peak_deviator_stress);
        if (t.suction == 0.0 && std::isnan(a.saturated_friction_angle)) {
            a.saturated_friction_angle = friction_angle(t.peak_deviator_stress, sigma_net);
            a.flow_factor = flow_factor(a.saturated_friction_angle);
        }
    }
    for (const auto& t : tests) {
        a.chi_consolidation.push_back(
            chi_from_contact_stress(t.consolidation_contact_radial_stress, sigma_net, t.suction));
        a.chi_peak.push_back(
            chi_from_contact_stress(t.peak_contact_radial_stress, sigma_net, t.suction));
        a.chi_critical.push_back(
            chi_from_contact_stress(t.critical_contact_radial_stress, sigma_net, t.suction));
        a.chi_strength.push_back(
            chi_from_strength(t.peak_deviator_stress, sigma_net, t.suction, a.flow_factor));
    }
    const std::size_t k = index_of_max(q);
    a.suction_of_max_peak_strength = k < s.size() ? s[k] : nan;
    a.max_peak_strength = k < s.size() ? q[k] : nan;
    double lo = fit_min, hi = fit_max;
    const bool detect = !(fit_min > 0.0) && !(fit_max > 0.0);
    if (detect) {
        const auto r = ascending_range(s, q, s_e);
        lo = r.first;
        hi = r.second;
    } else {
        if (!(lo > 0.0))
            lo = 0.0;
        if (!(hi > 0.0))
            hi = std::numeric_limits<double>::infinity();
    }
    a.fit = fit_power_law(s, a.chi_strength, s_e, lo, hi);
    a.fit.range_detected = detect;
    if (std::isnan(a.flow_factor))
        a.fit.note += (a.fit.note.empty() ? "" : "; ") + std::string("no s = 0 test: no φ'");
    return a;
}

} // namespace dempnm::lab
