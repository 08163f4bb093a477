#pragma once
// Quasi-static, suction-controlled invasion of a pore network: drainage (air displaces water) with
// trapping of water clusters that lose contact with the water reservoir, and imbibition (water
// displaces air) with trapping of air (model-brief §2.3, YADE 2PFV invasion1, OpenPNM).
//
// Rules (docs/pnm.md):
// * Drainage at suction s: a water pore q adjacent through throat t to air connected to the air
//   reservoir is drained when s ≥ P_d = max(P_e(t), P_body(q)) (P_body optional, YADE's γ/R_b).
// * Imbibition at suction s: an air pore q adjacent through t to water connected to the water
//   reservoir is refilled when s ≤ P_i = min(P_e(t), P_imb(q)), P_imb = f γ/R_b (YADE).
// * Trapping: a water (air) pore whose cluster — pores of that phase joined by open throats (YADE's
//   reservoir flood-fill: adjacency) — holds no water- (air-) reservoir pore is trapped and never
//   changes phase until the other process's invading phase reaches it and it joins again.
// * Reservoir pores: air-reservoir pores turn air at any s > 0 (through a virtual throat of
//   P_e = 0) and are never refilled; water-reservoir pores are never drained. A throat with
//   P_e = ∞ (no inscribed circle) is closed to both phases.
// * Throat state (D3): a throat is air-filled (`invaded`) once both its pores are connected air
//   and s ≥ P_e; it is water-filled whenever one of its pores holds water.
// Within a pressure step every event happens in the order of its threshold, exactly as a slow,
// continuous change of suction would order them, so stepping and the event-driven curve agree.
//
// Algorithms (all iterative, no recursion): a binary heap of candidate events (invasion
// percolation). Trapping when the invading phase has no trapped clusters (primary drainage): the
// events are found ignoring trapping and trapping is applied afterwards by processing them
// backwards with a union–find (Masson 2016; OpenPNM _find_trapped_pores), near-linear. Otherwise
// (the invading phase may rejoin trapped clusters, e.g. imbibition after drainage) trapping is
// tracked forward: each event removes a pore from the defending phase's graph, and interleaved
// breadth-first searches from its neighbours find the pieces it cuts off (smallest first).
#include "dempnm/core/types.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace dempnm::pnm {

enum class PoreState : std::uint8_t {
    water,         ///< water connected to the water reservoir
    trapped_water, ///< water cut off from the water reservoir
    air,           ///< air connected to the air reservoir
    trapped_air,   ///< air cut off from the air reservoir
};
inline bool holds_water(PoreState s) {
    return s == PoreState::water || s == PoreState::trapped_water;
}
const char* to_string(PoreState s);

/// The graph the invasion runs on (built from a PoreNetwork, or by hand in tests).
struct InvasionNetwork {
    std::size_t pore_count = 0;
    std::vector<std::array<Index, 2>> throat_pores;
    std::vector<double> throat_entry_pressure; ///< P_e [Pa]; ∞ = closed
    /// Optional extra drainage threshold of each pore body [Pa] (empty = none).
    std::vector<double> pore_drainage_pressure;
    /// Imbibition threshold of each pore body [Pa] (empty = ∞, i.e. the throat decides).
    std::vector<double> pore_imbibition_pressure;
    std::vector<std::uint8_t> air_reservoir; ///< 1: pore open to the air reservoir
    /// Entry pressure of the virtual throat between the air reservoir and each of its pores [Pa]
    /// (empty = 0: a reservoir pore turns air at any s > 0, YADE's convention).
    std::vector<double> air_reservoir_entry_pressure;
    std::vector<std::uint8_t> water_reservoir; ///< 1: pore open to the water reservoir
};

/// One pore changing phase.
struct InvasionEvent {
    Index pore = -1;
    Index throat = -1;      ///< throat it was entered through; −1 from the reservoir
    double threshold = 0.0; ///< P_d or P_i of that entry [Pa]
    double suction = 0.0;   ///< suction at which it happened (running max / min) [Pa]
};

/// How trapping is found: `automatic` uses the backward union–find whenever the invading phase
/// has no trapped clusters to rejoin (fast), the forward searches otherwise; `forward` always uses
/// the forward searches (the reference, for checks).
enum class TrappingAlgorithm { automatic, forward };

class Invasion {
  public:
    /// Starts saturated at suction 0 (water not connected to the water reservoir is trapped).
    /// Throws InputError if sizes disagree or no pore is open to the air reservoir.
    explicit Invasion(InvasionNetwork network, bool trapping = true,
                      TrappingAlgorithm algorithm = TrappingAlgorithm::automatic);

    /// Raise the suction to `s` (≥ suction()). Events are appended to `events` in the order they
    /// happen. s = +∞ drains completely: the suction afterwards is that of the last event (the
    /// largest suction the drainage needed), so throats still holding water stay so.
    void drain_to(double s, std::vector<InvasionEvent>* events = nullptr);
    /// Lower the suction to `s` (≤ suction(), ≥ 0).
    void imbibe_to(double s, std::vector<InvasionEvent>* events = nullptr);
    /// drain_to or imbibe_to, by direction.
    void apply_suction(double s, std::vector<InvasionEvent>* events = nullptr);
    /// Start from given pore states at suction `s` instead of saturation (the water's memory
    /// across network rebuilds): each pore holds water or air as given, water-reservoir pores
    /// water; trapping is found anew (water without a path to the water reservoir, air without
    /// one to the air reservoir); a throat is invaded when both its pores are connected air and
    /// s ≥ P_e. `drained_at` (optional) the pores' last drainage suctions. Call drain_to(s) and
    /// imbibe_to(s) afterwards to let the phases move where the new thresholds allow.
    void restore(std::span<const PoreState> state, double s,
                 std::span<const double> drained_at = {});

    double suction() const { return suction_; }
    const InvasionNetwork& network() const { return net_; }
    std::span<const PoreState> pore_state() const { return state_; }
    /// 1 for an air-filled throat.
    std::span<const std::uint8_t> throat_invaded() const { return invaded_; }
    /// Suction of the last drainage of each pore (NaN if never drained).
    std::span<const double> pore_drainage_suction() const { return drained_at_; }
    /// Throat of the last drainage of each pore (−1: reservoir or never).
    std::span<const Index> pore_entry_throat() const { return entry_throat_; }
    /// Suction of the last imbibition of each pore (NaN if never refilled).
    std::span<const double> pore_imbibition_suction() const { return refilled_at_; }

  private:
    struct Candidate {
        double key;   // threshold, negated for imbibition (the heap pops the smallest key)
        Index pore;   // pore to enter
        Index throat; // through this throat (−1: reservoir)
    };
    struct Later {
        bool operator()(const Candidate& a, const Candidate& b) const;
    };

    void step(double s, bool drainage, std::vector<InvasionEvent>* events);
    bool defending_edge(Index t, bool drainage) const;
    double threshold(Index t, Index q, bool drainage) const;
    void label_components(bool drainage);
    void remove_defending(Index v, bool drainage);
    void update_throats(bool drainage);

    InvasionNetwork net_;
    bool trapping_;
    TrappingAlgorithm algorithm_;
    double suction_ = 0.0;
    std::vector<Index> adj_offsets_;           // pore → (throat, pore) CSR
    std::vector<std::pair<Index, Index>> adj_; // (throat, neighbour)
    std::vector<std::uint8_t> open_;           // throat has finite P_e
    std::vector<PoreState> state_;
    std::vector<std::uint8_t> invaded_;
    std::vector<double> drained_at_, refilled_at_;
    std::vector<Index> entry_throat_;
    std::vector<double> best_key_; // per pore, within a step
    // Forward trapping: component of each defending pore, outlets per component.
    std::vector<Index> component_;
    std::vector<Index> component_outlets_;
    std::vector<std::uint32_t> visit_mark_;
    std::vector<int> visit_search_;
    std::uint32_t visit_stamp_ = 0;
};

/// S_r = Σ_{water pores counted} V / Σ_{pores counted} V (trapped water counts as water).
double degree_of_saturation(std::span<const PoreState> state, std::span<const double> volume,
                            std::span<const std::uint8_t> counted);

} // namespace dempnm::pnm
