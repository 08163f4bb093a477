// core: deterministic random numbers and the progress line's duration format.
#include "dempnm/core/progress.hpp"
#include "dempnm/core/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using dempnm::Progress;
using dempnm::Rng;

TEST(Rng, MatchesTheReferenceSequence) {
    // SplitMix64 seeding (its first output for seed 0 is the published 0xe220a8397b1dcdaf) and
    // xoshiro256**; values from an independent implementation of both.
    Rng zero(0);
    EXPECT_EQ(zero.state()[0], 0xe220a8397b1dcdafull);
    EXPECT_EQ(zero.state()[3], 0xf88bb8a8724c81ecull);
    EXPECT_EQ(zero.next_u64(), 0x99ec5f36cb75f2b4ull);
    EXPECT_EQ(zero.next_u64(), 0xbf6e1f784956452aull);
    EXPECT_EQ(zero.next_u64(), 0x1a5f849d4933e6e0ull);
    EXPECT_EQ(zero.next_u64(), 0x6aa594f1262d2d2cull);
    Rng r(42);
    EXPECT_EQ(r.next_u64(), 0x15780b2e0c2ec716ull);
    EXPECT_EQ(r.next_u64(), 0x6104d9866d113a7eull);
    EXPECT_EQ(Rng(42).uniform(), 0.08386297105988216);
}

TEST(Rng, SameSeedSameSequenceAndStateResumes) {
    Rng a(12345), b(12345), c(12346);
    bool differs = false;
    for (int i = 0; i < 1000; ++i) {
        const auto x = a.next_u64();
        EXPECT_EQ(x, b.next_u64());
        differs = differs || x != c.next_u64();
    }
    EXPECT_TRUE(differs);
    // Saving and restoring the state continues the same stream (checkpoints).
    const auto saved = a.state();
    std::vector<double> first;
    for (int i = 0; i < 10; ++i)
        first.push_back(a.uniform());
    Rng d(999);
    d.set_state(saved);
    for (int i = 0; i < 10; ++i)
        EXPECT_EQ(d.uniform(), first[i]);
}

TEST(Rng, UniformRanges) {
    Rng r(3);
    double lo = 1.0, hi = 0.0, sum = 0.0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        const double u = r.uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        lo = std::min(lo, u);
        hi = std::max(hi, u);
        sum += u;
        const double v = r.uniform(-2.0, 3.0);
        ASSERT_GE(v, -2.0);
        ASSERT_LT(v, 3.0);
    }
    EXPECT_LT(lo, 1e-3);
    EXPECT_GT(hi, 1.0 - 1e-3);
    EXPECT_NEAR(sum / n, 0.5, 0.01);
}

TEST(Progress, FormatDuration) {
    EXPECT_EQ(Progress::format_duration(0.0), "0.0s");
    EXPECT_EQ(Progress::format_duration(12.34), "12.3s");
    EXPECT_EQ(Progress::format_duration(59.94), "59.9s");
    EXPECT_EQ(Progress::format_duration(59.96), "1m00s"); // not "60.0s"
    EXPECT_EQ(Progress::format_duration(60.0), "1m00s");
    EXPECT_EQ(Progress::format_duration(185.0), "3m05s");
    EXPECT_EQ(Progress::format_duration(3599.0), "59m59s");
    EXPECT_EQ(Progress::format_duration(3599.7), "1h00m"); // not "59m60s"
    EXPECT_EQ(Progress::format_duration(3720.0), "1h02m");
    EXPECT_EQ(Progress::format_duration(100 * 3600.0 + 59 * 60.0), "100h59m");
    EXPECT_EQ(Progress::format_duration(-1.0), "?");
    EXPECT_EQ(Progress::format_duration(std::nan("")), "?");
    EXPECT_EQ(Progress::format_duration(std::numeric_limits<double>::infinity()), "?");
    EXPECT_EQ(Progress::format_duration(1e9), "?");
}

TEST(Progress, QuietPrintsNothing) {
    testing::internal::CaptureStderr();
    {
        Progress p("settling", /*quiet=*/true);
        p.update(0.5, "n=10");
        p.finish("done");
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}
