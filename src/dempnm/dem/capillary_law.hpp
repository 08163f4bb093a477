#pragma once
// The capillary attraction of the paper (Mahboobi Motlagh et al., Eqs. 1–3; model-brief §3.1): at a
// contact between spheres i and j, F_cap = s · π r_min² · β_c, attractive along the line of
// centres and added to the contact force. s is the suction, r_min the smaller radius, β_c the
// wetted fraction of the contact (Eq. 2, from the pore network's water, set by coupling/). The
// Coulomb limit of the contact uses the mechanical normal force only (model-brief §4.2).
//
// dem/ knows the force law and its per-particle factor β; where β comes from (a drained pore
// network) is coupling/'s business.
#include "dempnm/core/types.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace dempnm::dem {

/// How a contact's β_c is formed from its two particles (model-brief §8 D1).
enum class BetaRule : std::uint8_t {
    smaller = 0, ///< β of the smaller particle (whose r_min defines A_s); equal radii: the mean
    min = 1,     ///< min(β_i, β_j)
    mean = 2,    ///< (β_i + β_j) / 2
    edge = 3,    ///< a per-pair value (the wetted fraction of the facets containing both), from
                 ///< System::capillary_pairs; pairs without a value use `smaller`
};

/// F_cap = s π r_min² β  [N]  (paper Eqs. 1 and 3).
inline double capillary_force(double suction, double r_min, double beta) {
    return suction * pi * r_min * r_min * beta;
}

/// β_c of a contact by the rule (for `edge`, `pair_value` when has_pair_value, else `smaller`).
inline double contact_beta(BetaRule rule, double r_i, double r_j, double beta_i, double beta_j,
                           bool has_pair_value = false, double pair_value = 0.0) {
    switch (rule) {
    case BetaRule::min:
        return std::min(beta_i, beta_j);
    case BetaRule::mean:
        return 0.5 * (beta_i + beta_j);
    case BetaRule::edge:
        if (has_pair_value)
            return pair_value;
        [[fallthrough]];
    case BetaRule::smaller:
        break;
    }
    if (r_i < r_j)
        return beta_i;
    if (r_j < r_i)
        return beta_j;
    return 0.5 * (beta_i + beta_j);
}

/// Settings of the capillary attraction in the engine. Off (suction 0) by default: the step is
/// then exactly the dry one.
struct CapillaryParams {
    double suction = 0.0;      ///< s = u_a − u_w [Pa]; 0: no capillary force
    BetaRule rule = BetaRule::smaller;
    /// The force acts on contacts (overlap > 0) and, when > 0, on pairs whose surface gap is
    /// below gap_fraction · r_min (model-brief D4); the Verlet skin is widened to reach them.
    double gap_fraction = 0.0;
    bool active() const { return suction > 0.0; }
};

/// Per-pair β values keyed by the particles' stable ids (for BetaRule::edge): sorted by key.
struct PairValueTable {
    std::vector<std::uint64_t> key; ///< (min id << 32) | max id, ascending
    std::vector<double> value;

    static std::uint64_t key_of(std::int64_t a, std::int64_t b) {
        const auto lo = static_cast<std::uint64_t>(std::min(a, b));
        const auto hi = static_cast<std::uint64_t>(std::max(a, b));
        return (lo << 32) | hi;
    }
    /// The value of pair (a, b), or nullptr.
    const double* find(std::int64_t a, std::int64_t b) const {
        const std::uint64_t k = key_of(a, b);
        const auto it = std::lower_bound(key.begin(), key.end(), k);
        if (it == key.end() || *it != k)
            return nullptr;
        return &value[static_cast<std::size_t>(it - key.begin())];
    }
    std::size_t size() const { return key.size(); }
};

} // namespace dempnm::dem
