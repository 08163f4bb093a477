#include "dempnm/lab/swrc_analysis.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace dempnm::lab {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

struct Curve {
    std::vector<double> log_s, sr;
};

// Points with s > 0, in order.
Curve positive_points(std::span<const double> s, std::span<const double> sr) {
    Curve c;
    for (std::size_t i = 0; i < s.size() && i < sr.size(); ++i)
        if (s[i] > 0.0 && std::isfinite(s[i]) && std::isfinite(sr[i])) {
            c.log_s.push_back(std::log10(s[i]));
            c.sr.push_back(sr[i]);
        }
    return c;
}

// Piecewise-linear S_r(log10 s) through the points; constant beyond the ends.
double interpolate(const Curve& c, double x) {
    if (x <= c.log_s.front())
        return c.sr.front();
    if (x >= c.log_s.back())
        return c.sr.back();
    const auto it = std::upper_bound(c.log_s.begin(), c.log_s.end(), x);
    const std::size_t j = static_cast<std::size_t>(it - c.log_s.begin());
    const double x0 = c.log_s[j - 1], x1 = c.log_s[j];
    if (x1 <= x0)
        return c.sr[j];
    return c.sr[j - 1] + (c.sr[j] - c.sr[j - 1]) * (x - x0) / (x1 - x0);
}

double sum_of_squares(const std::vector<double>& s, const std::vector<double>& sr,
                      const Eigen::Vector3d& p) {
    double ss = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double d = van_genuchten(s[i], std::exp(p[0]), 1.0 + std::exp(p[1]), p[2]) - sr[i];
        ss += d * d;
    }
    return ss;
}

} // namespace

double van_genuchten(double suction, double alpha, double n, double residual) {
    const double m = 1.0 - 1.0 / n;
    const double se = std::pow(1.0 + std::pow(alpha * suction, n), -m);
    return residual + (1.0 - residual) * se;
}

VanGenuchtenFit fit_van_genuchten(std::span<const double> suction,
                                  std::span<const double> saturation) {
    VanGenuchtenFit fit;
    const Curve c = positive_points(suction, saturation);
    if (c.log_s.size() < 3)
        return fit;
    std::vector<double> s, sr;
    if (c.log_s.size() > 200) {
        // Staircase: the value reached at each suction (right-continuous steps).
        for (int k = 0; k < 200; ++k) {
            const double x = c.log_s.front() + (c.log_s.back() - c.log_s.front()) * k / 199.0;
            const auto it = std::upper_bound(c.log_s.begin(), c.log_s.end(), x);
            const std::size_t j = static_cast<std::size_t>(it - c.log_s.begin());
            s.push_back(std::pow(10.0, x));
            sr.push_back(c.sr[j == 0 ? 0 : j - 1]);
        }
    } else {
        for (std::size_t i = 0; i < c.log_s.size(); ++i) {
            s.push_back(std::pow(10.0, c.log_s[i]));
            sr.push_back(c.sr[i]);
        }
    }
    const double sr_min = *std::min_element(sr.begin(), sr.end());
    const double sr_max = *std::max_element(sr.begin(), sr.end());
    // Suction half way down, for the starting α.
    double s_half = s[s.size() / 2];
    for (std::size_t i = 0; i < s.size(); ++i)
        if (sr[i] <= 0.5 * (sr_min + sr_max)) {
            s_half = s[i];
            break;
        }
    const auto clamp_params = [&](Eigen::Vector3d& p) {
        p[1] = std::clamp(p[1], std::log(1e-3), std::log(200.0));
        p[2] = std::clamp(p[2], 0.0, std::max(0.0, sr_min));
    };
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_p = Eigen::Vector3d::Zero();
    for (double n0 : {1.5, 3.0, 8.0, 25.0}) {
        Eigen::Vector3d p(std::log(1.0 / s_half), std::log(n0 - 1.0), 0.9 * sr_min);
        clamp_params(p);
        double ss = sum_of_squares(s, sr, p);
        double lambda = 1e-3;
        for (int it = 0; it < 200; ++it) {
            // Normal equations J^T J, J^T r with the Jacobian by central differences.
            Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
            Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
            for (std::size_t i = 0; i < s.size(); ++i) {
                const double res =
                    van_genuchten(s[i], std::exp(p[0]), 1.0 + std::exp(p[1]), p[2]) - sr[i];
                Eigen::Vector3d g;
                for (int k = 0; k < 3; ++k) {
                    const double h = 1e-6 * std::max(1.0, std::abs(p[k]));
                    Eigen::Vector3d a = p, b = p;
                    a[k] += h;
                    b[k] -= h;
                    g[k] = (van_genuchten(s[i], std::exp(a[0]), 1.0 + std::exp(a[1]), a[2]) -
                            van_genuchten(s[i], std::exp(b[0]), 1.0 + std::exp(b[1]), b[2])) /
                           (2.0 * h);
                }
                jtj += g * g.transpose();
                jtr += g * res;
            }
            bool improved = false;
            for (int tries = 0; tries < 20 && !improved; ++tries) {
                Eigen::Matrix3d a = jtj;
                for (int k = 0; k < 3; ++k)
                    a(k, k) *= 1.0 + lambda;
                a += 1e-15 * Eigen::Matrix3d::Identity();
                Eigen::Vector3d q = p - a.ldlt().solve(jtr);
                clamp_params(q);
                const double ss_new = sum_of_squares(s, sr, q);
                if (ss_new < ss) {
                    improved = ss - ss_new > 1e-14 * (1.0 + ss);
                    p = q;
                    ss = ss_new;
                    lambda = std::max(1e-12, lambda * 0.3);
                    if (!improved)
                        break;
                } else {
                    lambda *= 10.0;
                }
            }
            if (!improved)
                break;
        }
        if (ss < best) {
            best = ss;
            best_p = p;
        }
    }
    double mean = 0.0;
    for (double v : sr)
        mean += v;
    mean /= static_cast<double>(sr.size());
    double ss_tot = 0.0;
    for (double v : sr)
        ss_tot += (v - mean) * (v - mean);
    fit.alpha = std::exp(best_p[0]);
    fit.n = 1.0 + std::exp(best_p[1]);
    fit.residual = best_p[2];
    fit.r_squared = ss_tot > 0.0 ? 1.0 - best / ss_tot : (best == 0.0 ? 1.0 : 0.0);
    fit.ok = std::isfinite(best);
    return fit;
}

TangentConstruction tangent_construction(std::span<const double> suction,
                                         std::span<const double> saturation, double saturated,
                                         double residual) {
    TangentConstruction t;
    const Curve c = positive_points(suction, saturation);
    if (c.log_s.size() < 2 || !(c.log_s.back() > c.log_s.front()))
        return t;
    const double h = 0.05; // half window [decades]
    const int grid = 2000;
    double best_slope = 0.0, best_x = nan;
    for (int k = 0; k <= grid; ++k) {
        const double x = c.log_s.front() + (c.log_s.back() - c.log_s.front()) * k / grid;
        const double slope = (interpolate(c, x + h) - interpolate(c, x - h)) / (2.0 * h);
        if (slope < best_slope) {
            best_slope = slope;
            best_x = x;
        }
    }
    if (!(best_slope < 0.0))
        return t;
    // Tangent through the window's mean point: S_r = y* + slope (x − x*).
    const double y = 0.5 * (interpolate(c, best_x + h) + interpolate(c, best_x - h));
    t.slope = best_slope;
    t.inflection_suction = std::pow(10.0, best_x);
    t.air_entry_suction = std::pow(10.0, best_x + (saturated - y) / best_slope);
    t.residual_suction = std::pow(10.0, best_x + (residual - y) / best_slope);
    t.ok = true;
    return t;
}

double suction_at_saturation(std::span<const double> suction, std::span<const double> saturation,
                             double target, bool staircase) {
    const Curve c = positive_points(suction, saturation);
    for (std::size_t i = 0; i < c.sr.size(); ++i) {
        if (c.sr[i] > target)
            continue;
        if (i == 0 || staircase)
            return std::pow(10.0, c.log_s[i]);
        const double y0 = c.sr[i - 1], y1 = c.sr[i];
        const double f = y0 > y1 ? (y0 - target) / (y0 - y1) : 1.0;
        return std::pow(10.0, c.log_s[i - 1] + f * (c.log_s[i] - c.log_s[i - 1]));
    }
    return nan;
}

} // namespace dempnm::lab
