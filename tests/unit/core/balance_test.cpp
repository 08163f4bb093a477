// ThreadShares (core/balance.hpp): the shares tile the items in whole quanta, start equal, and
// move to the split that equalises the threads' times when one thread is slower per item.
#include "dempnm/core/balance.hpp"

#include <gtest/gtest.h>

#include <cstddef>

using dempnm::ThreadShares;

namespace {

/// The shares tile [0, count): contiguous, in order, boundaries on multiples of `quantum`.
void expect_tiling(const ThreadShares& s, std::size_t count, std::size_t quantum) {
    std::size_t at = 0;
    for (std::size_t t = 0; t < s.team(); ++t) {
        const auto [a, b] = s.share(count, t, quantum);
        EXPECT_EQ(a, at) << "thread " << t;
        EXPECT_LE(a, b) << "thread " << t;
        if (t + 1 < s.team() && b < count) {
            EXPECT_EQ(b % quantum, 0u) << "thread " << t;
        }
        at = b;
    }
    EXPECT_EQ(at, count);
}

} // namespace

TEST(ThreadShares, StartEqualAndTileTheItems) {
    ThreadShares s;
    s.reset(3);
    expect_tiling(s, 1000, 8);
    expect_tiling(s, 7, 8); // fewer items than a quantum: all with the last thread
    expect_tiling(s, 0, 1);
    const auto [a, b] = s.share(3000, 1, 1);
    EXPECT_EQ(a, 1000u);
    EXPECT_EQ(b, 2000u);
}

TEST(ThreadShares, MoveToEqualTimesWhenAThreadIsSlower) {
    // Thread 1 takes twice as long per item and thread 0 has a fixed extra 10 % of the equal
    // share's time: the times are equal at x0 = (2 − 0.1 · 0.5)/3 of the items.
    ThreadShares s;
    s.reset(2);
    const std::size_t count = 100000;
    for (int step = 0; step < 400; ++step) {
        const auto [a0, b0] = s.share(count, 0);
        const auto [a1, b1] = s.share(count, 1);
        const double x0 = static_cast<double>(b0 - a0) / count;
        const double x1 = static_cast<double>(b1 - a1) / count;
        s.record(0, 1.0 * x0 + 0.05);
        s.record(1, 2.0 * x1);
        s.rebalance();
        expect_tiling(s, count, 1);
    }
    const auto [a0, b0] = s.share(count, 0);
    const double x0 = static_cast<double>(b0 - a0) / count;
    EXPECT_NEAR(x0, (2.0 - 0.05) / 3.0, 1e-3);
}

TEST(ThreadShares, AStepWithoutEveryThreadsTimeChangesNothing) {
    ThreadShares s;
    s.reset(2);
    s.record(0, 1.0); // thread 1 did not time its share
    s.rebalance();
    EXPECT_EQ(s.share(1000, 0).second, 500u);
    // and the next complete step is not mixed with the stale time
    s.record(0, 1.0);
    s.record(1, 1.0);
    s.rebalance();
    EXPECT_EQ(s.share(1000, 0).second, 500u);
}

TEST(ThreadShares, NoShareFallsBelowTheFloor) {
    ThreadShares s;
    s.reset(2);
    for (int step = 0; step < 1000; ++step) {
        s.record(0, 1e-3);
        s.record(1, 1.0); // a thread a thousand times slower
        s.rebalance();
    }
    const auto [a1, b1] = s.share(1000, 1);
    EXPECT_GE(b1 - a1, static_cast<std::size_t>(1000 * 0.5 * ThreadShares::floor) - 1);
}
