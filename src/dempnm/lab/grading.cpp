#include "dempnm/lab/grading.hpp"

#include "dempnm/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace dempnm::lab {

std::vector<double> sample_uniform_diameters(std::size_t n, double d_min, double d_max, Rng& rng) {
    std::vector<double> d(n);
    for (auto& x : d) x = rng.uniform(d_min, d_max);
    return d;
}

RangeGrading range_grading(const std::string& name) {
    if (name == "uniform_by_number") return RangeGrading::uniform_by_number;
    if (name == "uniform_by_mass") return RangeGrading::uniform_by_mass;
    if (name == "log_uniform_by_mass") return RangeGrading::log_uniform_by_mass;
    throw InputError("specimen.grading = '" + name +
                     "', expected uniform_by_number, uniform_by_mass or log_uniform_by_mass");
}

std::string range_grading_name(RangeGrading g) {
    switch (g) {
    case RangeGrading::uniform_by_number: return "uniform_by_number";
    case RangeGrading::uniform_by_mass: return "uniform_by_mass";
    case RangeGrading::log_uniform_by_mass: return "log_uniform_by_mass";
    }
    return "?";
}

std::vector<double> sample_range_grading(std::size_t n, RangeGrading g, double a, double b,
                                         Rng& rng) {
    if (g == RangeGrading::uniform_by_number || a == b) return sample_uniform_diameters(n, a, b, rng);
    // Number density ∝ mass density / d³: ∝ d⁻³ (uniform by mass) or d⁻⁴ (log-uniform by
    // mass); the number CDF (a^-k − d^-k)/(a^-k − b^-k), k = 2 or 3, inverts in closed form.
    const double k = g == RangeGrading::uniform_by_mass ? 2.0 : 3.0;
    const double ak = std::pow(a, -k), bk = std::pow(b, -k);
    std::vector<double> d(n);
    for (auto& x : d) x = std::clamp(std::pow(ak - rng.uniform() * (ak - bk), -1.0 / k), a, b);
    return d;
}

double range_grading_passing(RangeGrading g, double a, double b, double d) {
    if (d <= a) return 0.0;
    if (d >= b) return 100.0;
    switch (g) {
    case RangeGrading::uniform_by_number:
        return 100.0 * (std::pow(d, 4) - std::pow(a, 4)) / (std::pow(b, 4) - std::pow(a, 4));
    case RangeGrading::uniform_by_mass: return 100.0 * (d - a) / (b - a);
    case RangeGrading::log_uniform_by_mass: return 100.0 * std::log(d / a) / std::log(b / a);
    }
    return 0.0;
}

std::vector<double> sample_grading_curve(std::size_t n, const std::vector<GradingPoint>& curve,
                                         Rng& rng) {
    if (curve.size() < 2) throw InputError("grading curve: needs at least two points");
    for (std::size_t k = 0; k < curve.size(); ++k) {
        const auto& p = curve[k];
        if (!(p.diameter > 0.0) || !(p.percent_passing >= 0.0 && p.percent_passing <= 100.0))
            throw InputError("grading curve: point " + std::to_string(k + 1) +
                             " needs diameter > 0 and 0 <= percent passing <= 100");
        if (k > 0 && (p.diameter <= curve[k - 1].diameter ||
                      p.percent_passing < curve[k - 1].percent_passing))
            throw InputError("grading curve: point " + std::to_string(k + 1) +
                             " must have a larger diameter and no smaller percent passing than "
                             "the point before");
    }
    if (curve.front().percent_passing != 0.0 || curve.back().percent_passing != 100.0)
        throw InputError("grading curve: must start at 0 % passing and end at 100 % passing");
    // Number density ∝ (dF/dd)/d³ (a mass fraction dF holds dF/(ρπd³/6) particles). Integrate the
    // number CDF on a fine log grid and invert it.
    const int sub = 200;
    std::vector<double> grid_d, grid_cdf;
    double cum = 0.0;
    grid_d.push_back(curve.front().diameter);
    grid_cdf.push_back(0.0);
    for (std::size_t k = 0; k + 1 < curve.size(); ++k) {
        const double l0 = std::log(curve[k].diameter), l1 = std::log(curve[k + 1].diameter);
        const double dF = (curve[k + 1].percent_passing - curve[k].percent_passing) / 100.0;
        for (int s = 1; s <= sub; ++s) {
            const double la = l0 + (l1 - l0) * (s - 1) / sub;
            const double lb = l0 + (l1 - l0) * s / sub;
            const double dmid = std::exp(0.5 * (la + lb));
            cum += dF / sub / (dmid * dmid * dmid);
            grid_d.push_back(std::exp(lb));
            grid_cdf.push_back(cum);
        }
    }
    std::vector<double> d(n);
    for (auto& x : d) {
        const double u = rng.uniform() * cum;
        const auto it = std::upper_bound(grid_cdf.begin(), grid_cdf.end(), u);
        std::size_t b = static_cast<std::size_t>(it - grid_cdf.begin());
        b = std::clamp<std::size_t>(b, 1, grid_cdf.size() - 1);
        const double c0 = grid_cdf[b - 1], c1 = grid_cdf[b];
        const double t = c1 > c0 ? (u - c0) / (c1 - c0) : 0.0;
        x = std::exp(std::log(grid_d[b - 1]) + t * (std::log(grid_d[b]) - std::log(grid_d[b - 1])));
    }
    return d;
}

double percent_passing(const std::vector<double>& diameters, double d) {
    double below = 0.0, total = 0.0;
    for (double x : diameters) {
        const double m = x * x * x;
        total += m;
        if (x <= d) below += m;
    }
    return total > 0.0 ? 100.0 * below / total : 0.0;
}

GradingFigures grading_figures(std::vector<double> d) {
    GradingFigures g;
    if (d.empty()) return g;
    std::sort(d.begin(), d.end());
    std::vector<double> cum(d.size());
    double total = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
        total += d[k] * d[k] * d[k];
        cum[k] = total;
    }
    auto at = [&](double fraction) {
        const double target = fraction * total;
        const auto it = std::lower_bound(cum.begin(), cum.end(), target);
        const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - cum.begin()), d.size() - 1);
        if (k == 0) return d[0];
        const double t = (target - cum[k - 1]) / (cum[k] - cum[k - 1]);
        return d[k - 1] + t * (d[k] - d[k - 1]);
    };
    g.d10 = at(0.10);
    g.d30 = at(0.30);
    g.d50 = at(0.50);
    g.d60 = at(0.60);
    g.uniformity = g.d60 / g.d10;
    g.curvature = g.d30 * g.d30 / (g.d10 * g.d60);
    g.d_min = d.front();
    g.d_max = d.back();
    return g;
}

} // namespace dempnm::lab
