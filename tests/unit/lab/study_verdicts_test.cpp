// The report's verdict on the paper's strength maximum ("peak strength rises with suction to
// ≈ 40 kPa, then falls"), noise-aware: reproduced only for a maximum at 30–50 kPa that stands above
// both ends by more than the noise; not reproduced when every test at 30–50 kPa lies below the
// largest strength by more than the noise, wherever that is (an end included); otherwise not
// resolved.
#include "dempnm/lab/study/study_detail.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

using namespace dempnm::lab;
using study_detail::Outcome;

namespace {

/// Tests at the study's nine suctions with these peak strengths [kPa], each with q noise σ [kPa].
std::vector<StudyTest> make_tests(const std::vector<double>& q_kpa, double noise_kpa) {
    const double suctions[] = {0, 10, 20, 30, 40, 50, 60, 80, 100};
    std::vector<StudyTest> tests;
    for (std::size_t i = 0; i < q_kpa.size(); ++i) {
        StudyTest t;
        t.suction = suctions[i] * 1e3;
        t.figures.suction = t.suction;
        t.figures.peak_deviator_stress = q_kpa[i] * 1e3;
        t.deviator_stress_noise = noise_kpa * 1e3;
        tests.push_back(t);
    }
    return tests;
}

Outcome strength_maximum(const std::vector<StudyTest>& tests) {
    StudyAnalysis a;
    a.air_entry_suction = 20e3;
    a.chi_consolidation.assign(tests.size(), study_detail::nan); // (the χ = S_r verdict's input)
    for (const auto& t : tests)
        if (t.figures.peak_deviator_stress > a.max_peak_strength) {
            a.max_peak_strength = t.figures.peak_deviator_stress;
            a.suction_of_max_peak_strength = t.suction;
        }
    const auto v = study_detail::verdicts(tests, a);
    const auto it = std::find_if(v.begin(), v.end(), [](const study_detail::Verdict& d) {
        return d.paper.rfind("peak strength", 0) == 0;
    });
    EXPECT_NE(it, v.end());
    return it == v.end() ? Outcome::unresolved : it->outcome;
}

} // namespace

TEST(StudyVerdicts, AMaximumAt40kPaAboveBothEndsIsReproduced) {
    EXPECT_EQ(strength_maximum(make_tests({10, 14, 18, 21, 23, 22, 19, 16, 14}, 0.4)),
              Outcome::reproduced);
}

TEST(StudyVerdicts, AMaximumAtTheLargestSuctionAboveEveryTestAt30To50kPaIsNotReproduced) {
    // This study's figures (session 14, 20,258 spheres): the maximum at 100 kPa is within the
    // noise of the 80 kPa test, so where it lies is unresolved, but not at 30–50 kPa.
    EXPECT_EQ(
        strength_maximum(make_tests({11.7, 13.2, 14.6, 12.8, 13.3, 13.5, 14.0, 14.6, 15.4}, 0.4)),
        Outcome::not_reproduced);
}

TEST(StudyVerdicts, AMaximumWithinTheNoiseOfTheTestsAt30To50kPaIsNotResolved) {
    // The same strengths with three times the noise: the 40–50 kPa tests could hold the maximum.
    EXPECT_EQ(
        strength_maximum(make_tests({11.7, 13.2, 14.6, 12.8, 13.3, 13.5, 14.0, 14.6, 15.4}, 1.2)),
        Outcome::unresolved);
    // A flat curve: nothing decides.
    EXPECT_EQ(
        strength_maximum(make_tests({12, 12.1, 12.2, 12.1, 12.3, 12.2, 12.1, 12.2, 12.1}, 0.4)),
        Outcome::unresolved);
}

TEST(StudyVerdicts, AResolvedInteriorMaximumOutside30To50kPaIsNotReproduced) {
    EXPECT_EQ(strength_maximum(make_tests({10, 11, 12, 13, 14, 16, 18, 22, 14}, 0.4)),
              Outcome::not_reproduced);
}
