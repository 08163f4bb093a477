#include "dempnm/lab/study/study_detail.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::lab::study_detail {
namespace {

double or_zero(double v) {
    return std::isfinite(v) ? v : 0.0;
}

} // namespace

std::vector<Verdict> verdicts(const std::vector<StudyTest>& tests, const StudyAnalysis& a) {
    std::vector<Verdict> v;
    {
        Verdict d{"air-entry suction ≈ 20 kPa (Fig. 1)",
                  "s_e = " + show(a.air_entry_suction / kPa, "%.1f") +
                      " kPa (tangent construction)",
                  "15 kPa ≤ s_e ≤ 25 kPa"};
        d.set(a.air_entry_suction >= 15 * kPa && a.air_entry_suction <= 25 * kPa);
        v.push_back(d);
    }
    {
        // Noise-aware: q_peak of each test is read off a fluctuating signal (its noise σ from
        // deviator_stress_noise); the maximum counts as an interior one only if it stands above
        // the tests at the smallest and the largest suction by more than 2 √(σ_max² + σ_end²).
        const double smax = a.suction_of_max_peak_strength;
        const double qmax = a.max_peak_strength;
        std::size_t imax = 0;
        for (std::size_t i = 0; i < tests.size(); ++i)
            if (tests[i].figures.peak_deviator_stress == qmax)
                imax = i;
        const auto margin = [&](std::size_t i) {
            return 2.0 * std::hypot(or_zero(tests[i].deviator_stress_noise),
                                    or_zero(tests[imax].deviator_stress_noise));
        };
        const auto q = [&](std::size_t i) { return tests[i].figures.peak_deviator_stress; };
        const bool enough = tests.size() >= 3;
        const bool interior = enough && imax > 0 && imax + 1 < tests.size();
        const std::size_t last = tests.empty() ? 0 : tests.size() - 1;
        const bool resolved = interior && qmax - q(0) > margin(0) && qmax - q(last) > margin(last);
        // A maximum at an end is not resolved either if an interior test is within the noise.
        bool end_within_noise = false;
        if (enough && !interior)
            for (std::size_t i = 1; i < last; ++i)
                end_within_noise = end_within_noise || qmax - q(i) <= margin(i);
        // Where the maximum can lie: at the tests within the noise of it. The paper puts it at
        // 30–50 kPa; where every test there lies below it by more than the noise, it lies
        // elsewhere, wherever that is (a maximum at an end, say, within the noise of its
        // neighbour: unresolved where, but not at 30–50 kPa).
        bool band_tested = false, band_possible = false;
        for (std::size_t i = 0; i < tests.size(); ++i)
            if (tests[i].suction >= 30 * kPa && tests[i].suction <= 50 * kPa) {
                band_tested = true;
                band_possible = band_possible || qmax - q(i) <= margin(i);
            }
        const bool elsewhere = enough && band_tested && !band_possible;
        double noise = 0.0;
        for (const auto& t : tests)
            noise = std::max(noise, or_zero(t.deviator_stress_noise));
        Verdict d{"peak strength rises with suction to ≈ 40 kPa, then falls (Figs. 2, 5)",
                  "largest q_peak = " + show(qmax / kPa, "%.1f") +
                      " kPa at s = " + show(smax / kPa, "%.0f") + " kPa" +
                      (resolved   ? ", above both ends by more than the noise"
                       : interior ? ", above the ends by less than the noise"
                                  : ", not an interior maximum") +
                      (elsewhere && !resolved
                           ? ", above every test at 30–50 kPa by more than the noise"
                           : "") +
                      "; q noise up to ±" + show(noise / kPa, "%.1f") + " kPa",
                  "maximum at 30–50 kPa, above the strength at the smallest and the largest "
                  "suction by more than 2 √(σ_max² + σ_end²) (σ: each test's q noise); not "
                  "reproduced either where every test at 30–50 kPa lies below the largest "
                  "strength by more than that"};
        if (resolved)
            d.set(smax >= 30 * kPa && smax <= 50 * kPa);
        else if (elsewhere)
            d.set(false);
        else if ((interior || end_within_noise) || !enough)
            d.outcome = Outcome::unresolved;
        else
            d.set(false);
        v.push_back(d);
    }
    {
        Verdict d{"χ = (s_e/s)^Ω with Ω = 0.55, R² = 0.99 (Fig. 5)",
                  a.fit.ok ? "Ω = " + show(a.fit.omega, "%.3f") + " ± " +
                                 show(a.fit.omega_std_error, "%.3f") +
                                 ", R² = " + show(a.fit.r2, "%.3f") + " over " +
                                 std::to_string(a.fit.used.size()) + " test(s)" +
                                 (a.fit.r2 < 0.0 ? " (R² < 0: the power law through χ(s_e) = 1 "
                                                   "fits worse than a constant χ)"
                                                 : "")
                           : "no fit (" + a.fit.note + ")",
                  "|Ω − 0.55| ≤ 0.1 (not resolved: fewer than 3 points, or 0.55 within 2 "
                  "standard errors)"};
        if (!a.fit.ok)
            d.set(false);
        else if (std::abs(a.fit.omega - 0.55) <= 0.1)
            d.set(true);
        else if (a.fit.used.size() < 3 ||
                 std::abs(a.fit.omega - 0.55) <= 2.0 * a.fit.omega_std_error)
            d.outcome = Outcome::unresolved;
        else
            d.set(false);
        v.push_back(d);
    }
    {
        double sum = 0.0;
        int n = 0;
        for (std::size_t i = 0; i < tests.size(); ++i)
            if (tests[i].suction > 0.0 && std::isfinite(a.chi_consolidation[i]) &&
                std::isfinite(tests[i].figures.degree_of_saturation)) {
                sum += std::abs(a.chi_consolidation[i] - tests[i].figures.degree_of_saturation);
                ++n;
            }
        const double mad = n > 0 ? sum / n : nan;
        // χ nearest saturation: the test with s > 0 and the largest S_r.
        std::size_t wet = tests.size();
        for (std::size_t i = 0; i < tests.size(); ++i)
            if (tests[i].suction > 0.0 && std::isfinite(a.chi_consolidation[i]) &&
                (wet == tests.size() ||
                 tests[i].figures.degree_of_saturation > tests[wet].figures.degree_of_saturation))
                wet = i;
        const std::string nearest =
            wet == tests.size()
                ? ""
                : "; nearest saturation χ = " + show(a.chi_consolidation[wet], "%.3f") +
                      " at S_r = " + show(tests[wet].figures.degree_of_saturation, "%.3f") +
                      " (s = " + show(tests[wet].suction / kPa, "%g") + " kPa)";
        Verdict d{"χ at the end of consolidation follows χ = S_r (Fig. 4)",
                  "mean |χ − S_r| = " + show(mad, "%.3f") + " over " + std::to_string(n) +
                      " test(s) with s > 0" + nearest,
                  "mean |χ − S_r| ≤ 0.1"};
        d.set(n > 0 && mad <= 0.1);
        v.push_back(d);
    }
    return v;
}

} // namespace dempnm::lab::study_detail
