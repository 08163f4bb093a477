#pragma once
// Contiguous thread shares of a loop that follow the threads' measured speed.
//
// A parallel phase ends when its slowest thread does. Equal shares by count are not equal work:
// the threads' shares differ in cache misses (a pair whose particles another core just updated),
// in wall contacts, and a virtual CPU can be slower than its neighbour for minutes. Each step,
// every thread times its share of the phase; after the region the shares move a little towards
// the split that would have made those times equal (each thread's share in proportion to its
// measured items per second), smoothed over tens of steps so that the noise of single steps
// averages out.
//
// Only who computes what changes, never the arithmetic: every loop that uses these shares writes
// each result to its own slot in a fixed order (core/parallel.hpp), so results stay bit-identical
// whatever the split, the thread count and the timings. Not state: checkpoints skip it.
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace dempnm {

class ThreadShares {
  public:
    /// Smoothing of the move towards the measured balance, per step (0 < rate ≤ 1).
    static constexpr double rate = 1.0 / 16.0;
    /// No share goes below this fraction of an equal one (nor above 2 − this).
    static constexpr double floor = 0.5;

    /// Equal shares for a team of `team` threads (kept if the team is unchanged).
    void reset(std::size_t team) {
        if (weight_.size() == team)
            return;
        weight_.assign(team, 1.0 / static_cast<double>(team));
        seconds_.assign(team, 0.0);
    }
    std::size_t team() const { return weight_.size(); }

    /// Items [begin, end) of thread t among `count` items; boundaries are multiples of `quantum`
    /// (except the last, `count`). The same weights give every thread the same boundaries.
    std::pair<std::size_t, std::size_t> share(std::size_t count, std::size_t t,
                                              std::size_t quantum = 1) const {
        return {boundary(count, t, quantum), boundary(count, t + 1, quantum)};
    }

    /// Thread t's time for its share of this step's phase [s] (written by thread t only).
    void record(std::size_t t, double seconds) { seconds_[t] = seconds; }

    /// After the parallel region: move the weights towards the measured balance, and forget the
    /// times. A step in which a thread did not time its share changes nothing.
    void rebalance() {
        const std::size_t team = weight_.size();
        if (team < 2)
            return;
        // Each thread's speed (share per second) is written over its time, then forgotten.
        bool complete = true;
        for (double s : seconds_)
            complete = complete && s > 0.0;
        if (!complete) {
            std::fill(seconds_.begin(), seconds_.end(), 0.0);
            return;
        }
        double total = 0.0;
        for (std::size_t t = 0; t < team; ++t) {
            seconds_[t] = weight_[t] / seconds_[t];
            total += seconds_[t];
        }
        const double equal = 1.0 / static_cast<double>(team);
        double sum = 0.0;
        for (std::size_t t = 0; t < team; ++t) {
            const double target = seconds_[t] / total;
            seconds_[t] = 0.0;
            weight_[t] = std::clamp(weight_[t] + rate * (target - weight_[t]), floor * equal,
                                    (2.0 - floor) * equal);
            sum += weight_[t];
        }
        for (double& w : weight_)
            w /= sum;
    }

  private:
    std::size_t boundary(std::size_t count, std::size_t t, std::size_t quantum) const {
        if (t == 0)
            return 0;
        if (t >= weight_.size())
            return count;
        double before = 0.0;
        for (std::size_t s = 0; s < t; ++s)
            before += weight_[s];
        const auto units = static_cast<std::size_t>(
            before * static_cast<double>(count) / static_cast<double>(quantum) + 0.5);
        return std::min(count, units * quantum);
    }
    std::vector<double> weight_; ///< fraction of the items of each thread; sums to 1
    std::vector<double> seconds_;
};

} // namespace dempnm
