// Drainage and imbibition with trapping: hand-made networks with known answers, then invariants on
// a network extracted from a random packing.
#include "dempnm/core/error.hpp"
#include "dempnm/lab/swrc.hpp"
#include "dempnm/lab/swrc_test_packing.hpp"
#include "dempnm/pnm/invasion.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>

namespace dempnm::pnm {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
using S = PoreState;

// A graph from throat list and entry pressures; unit pore volumes.
InvasionNetwork graph(std::size_t pores, std::vector<std::array<Index, 2>> throats,
                      std::vector<double> entry, std::vector<Index> air, std::vector<Index> water) {
    InvasionNetwork n;
    n.pore_count = pores;
    n.throat_pores = std::move(throats);
    n.throat_entry_pressure = std::move(entry);
    n.air_reservoir.assign(pores, 0);
    n.water_reservoir.assign(pores, 0);
    for (Index p : air)
        n.air_reservoir[p] = 1;
    for (Index p : water)
        n.water_reservoir[p] = 1;
    return n;
}

double saturation(const Invasion& inv) {
    const std::vector<double> v(inv.pore_state().size(), 1.0);
    return degree_of_saturation(inv.pore_state(), v, {});
}

// Air at pore 0, water drains at pore 4: 0 –1– 1 –3– 2 –2– 3 –5– 4.
TEST(PnmInvasion, ChainGivesTheRunningMaximumStaircase) {
    Invasion inv(graph(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}}, {1, 3, 2, 5}, {0}, {4}));
    std::vector<InvasionEvent> ev;
    inv.drain_to(inf, &ev);
    ASSERT_EQ(ev.size(), 4u); // pore 4 is the water reservoir: never drained
    EXPECT_EQ(ev[0].pore, 0);
    EXPECT_EQ(ev[0].throat, -1);
    EXPECT_EQ(ev[0].suction, 0.0);
    EXPECT_EQ(ev[1].pore, 1);
    EXPECT_EQ(ev[1].suction, 1.0);
    EXPECT_EQ(ev[2].pore, 2);
    EXPECT_EQ(ev[2].suction, 3.0);
    EXPECT_EQ(ev[3].pore, 3);
    EXPECT_EQ(ev[3].threshold, 2.0);
    EXPECT_EQ(ev[3].suction, 3.0); // behind a tighter throat: drained at the running maximum
    EXPECT_EQ(inv.suction(), 3.0);
    EXPECT_DOUBLE_EQ(saturation(inv), 1.0 / 5.0);
    // Throat 3 (P_e = 5) holds water: pore 4 is water.
    EXPECT_EQ(inv.throat_invaded()[3], 0);
    EXPECT_EQ(inv.throat_invaded()[1], 1);
}

TEST(PnmInvasion, PressureStepsOnTheChain) {
    Invasion inv(graph(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}}, {1, 3, 2, 5}, {0}, {4}));
    inv.drain_to(0.5);
    EXPECT_DOUBLE_EQ(saturation(inv), 4.0 / 5.0); // the reservoir pore only
    inv.drain_to(2.5);
    EXPECT_DOUBLE_EQ(saturation(inv), 3.0 / 5.0);
    EXPECT_EQ(inv.pore_state()[2], S::water);
    inv.drain_to(3.0);
    EXPECT_DOUBLE_EQ(saturation(inv), 1.0 / 5.0);
    EXPECT_DOUBLE_EQ(inv.pore_drainage_suction()[3], 3.0);
    EXPECT_EQ(inv.pore_entry_throat()[3], 2);
}

// T-junction at pore 1: branches 1–2 (P_e 4) and 1–3 (P_e 2), each draining to its own outlet
// through a tight throat: the easier branch goes first.
TEST(PnmInvasion, TJunctionInvadesTheEasierBranchFirst) {
    Invasion inv(graph(6, {{0, 1}, {1, 2}, {1, 3}, {2, 4}, {3, 5}}, {1, 4, 2, 9, 9}, {0}, {4, 5}));
    std::vector<InvasionEvent> ev;
    inv.drain_to(inf, &ev);
    ASSERT_EQ(ev.size(), 4u);
    EXPECT_EQ(ev[2].pore, 3);
    EXPECT_EQ(ev[2].suction, 2.0);
    EXPECT_EQ(ev[3].pore, 2);
    EXPECT_EQ(ev[3].suction, 4.0);
}

// Dead end 1–3–4 off the main line 0–1–2 (water drains at 2): once pore 1 is air, the water in 3
// and 4 has no way out and stays, whatever the suction.
TEST(PnmInvasion, DeadEndWaterIsTrapped) {
    const auto net = graph(5, {{0, 1}, {1, 2}, {1, 3}, {3, 4}}, {1, 2, 5, 0.5}, {0}, {2});
    Invasion inv(net);
    inv.drain_to(1e9);
    EXPECT_EQ(inv.pore_state()[1], S::air);
    EXPECT_EQ(inv.pore_state()[3], S::trapped_water);
    EXPECT_EQ(inv.pore_state()[4], S::trapped_water);
    EXPECT_EQ(inv.pore_state()[2], S::water);
    EXPECT_DOUBLE_EQ(saturation(inv), 3.0 / 5.0);
    // Without trapping the dead end drains at P_e = 5 (pore 4 behind it at the running max).
    Invasion free(net, false);
    std::vector<InvasionEvent> ev;
    free.drain_to(inf, &ev);
    EXPECT_EQ(free.pore_state()[3], S::air);
    EXPECT_EQ(free.pore_state()[4], S::air);
    EXPECT_DOUBLE_EQ(free.pore_drainage_suction()[4], 5.0);
    EXPECT_DOUBLE_EQ(saturation(free), 1.0 / 5.0);
}

// The water's memory (restore): a drained state restored at its suction is the same state;
// a trapped cluster stays trapped even where the new entry pressures would let it drain from
// saturation, and the drainage goes on from the restored air where it can.
TEST(PnmInvasion, RestoreKeepsTrappedWaterAndDrainsOnFromTheRestoredAir) {
    // Chain with a dead end: 0 (air) –1– 1 –2– 2 (water outlet); 1 –5– 3 –0.5– 4.
    const auto net = graph(5, {{0, 1}, {1, 2}, {1, 3}, {3, 4}}, {1, 2, 5, 0.5}, {0}, {2});
    Invasion inv(net);
    inv.drain_to(1.5);
    // 0 and 1 air, 2 outlet water; 3, 4 cut off behind pore 1.
    ASSERT_EQ(inv.pore_state()[1], S::air);
    ASSERT_EQ(inv.pore_state()[3], S::trapped_water);
    const std::vector<PoreState> before(inv.pore_state().begin(), inv.pore_state().end());
    Invasion again(net);
    again.restore(before, 1.5);
    again.drain_to(1.5);
    for (std::size_t p = 0; p < before.size(); ++p)
        EXPECT_EQ(again.pore_state()[p], before[p]) << p;
    EXPECT_EQ(again.throat_invaded()[0], 1);
    // Restored, the trapped cluster stays trapped: nothing can drain it.
    Invasion kept(net);
    kept.restore(before, 1.5);
    kept.drain_to(3.0);
    EXPECT_EQ(kept.pore_state()[3], S::trapped_water);
    EXPECT_EQ(kept.pore_state()[4], S::trapped_water);
    // A drained pore whose throat has narrowed above s: from saturation it would hold water,
    // restored it stays air (refilling would need an imbibition threshold). Chain 0 (air) –1–
    // 1 –1.2– 3 –3– 2 (outlet): at s = 1.5 pores 1 and 3 drain; then the 1–3 throat narrows.
    const auto open_chain = graph(4, {{0, 1}, {1, 3}, {3, 2}}, {1, 1.2, 3}, {0}, {2});
    Invasion dried(open_chain);
    dried.drain_to(1.5);
    ASSERT_EQ(dried.pore_state()[3], S::air);
    const std::vector<PoreState> drained(dried.pore_state().begin(), dried.pore_state().end());
    const auto narrowed = graph(4, {{0, 1}, {1, 3}, {3, 2}}, {1, 2, 3}, {0}, {2});
    Invasion fresh(narrowed);
    fresh.drain_to(1.5);
    EXPECT_EQ(fresh.pore_state()[3], S::water);
    Invasion remembered(narrowed);
    remembered.restore(drained, 1.5, dried.pore_drainage_suction());
    remembered.drain_to(1.5);
    EXPECT_EQ(remembered.pore_state()[3], S::air);
    EXPECT_DOUBLE_EQ(remembered.pore_drainage_suction()[3], dried.pore_drainage_suction()[3]);
    // Air restored where it was; the throat to the outlet has narrowed below s: pore 2 stays
    // water, and a restored air pore with no path to the air reservoir is trapped air.
    std::vector<PoreState> odd = before;
    odd[4] = S::air; // air inside the trapped cluster
    Invasion t(net);
    t.restore(odd, 1.5);
    EXPECT_EQ(t.pore_state()[4], S::trapped_air);
    EXPECT_EQ(t.pore_state()[2], S::water);
    EXPECT_THROW(t.restore(std::vector<PoreState>(3, S::water), 1.5), InputError);
    EXPECT_THROW(t.restore(before, -1.0), InputError);
}

// Loop 1–2–3–1 with the outlet at 3: draining 2 first does not cut anything off.
TEST(PnmInvasion, LoopKeepsWaterConnected) {
    const auto net = graph(5, {{0, 1}, {1, 2}, {2, 3}, {1, 3}, {3, 4}}, {1, 2, 3, 6, 9}, {0}, {4});
    for (auto algo : {TrappingAlgorithm::automatic, TrappingAlgorithm::forward}) {
        Invasion inv(net, true, algo);
        inv.drain_to(2.5);
        EXPECT_EQ(inv.pore_state()[2], S::air);
        EXPECT_EQ(inv.pore_state()[3], S::water);
        inv.drain_to(inf);
        EXPECT_EQ(inv.pore_state()[3], S::air);
        EXPECT_EQ(inv.pore_state()[4], S::water);
    }
}

// Water drains at pores 3 and 5. After complete drainage water re-enters at P_i = min(P_e, P_body):
// refilling pore 1 cuts pore 4 off from the air reservoir (pore 0) before pore 4's own threshold is
// reached: trapped air.
TEST(PnmInvasion, ImbibitionTrapsAir) {
    auto net = graph(6, {{0, 1}, {1, 2}, {2, 3}, {1, 4}, {4, 5}}, {2, 3, 4, 5, 6}, {0}, {3, 5});
    net.pore_imbibition_pressure = {inf, 1.0, 1.5, inf, 0.5, 0.4};
    Invasion inv(net);
    inv.drain_to(inf);
    EXPECT_EQ(inv.pore_state()[4], S::air);
    EXPECT_EQ(inv.pore_state()[5], S::water);
    std::vector<InvasionEvent> wet;
    inv.imbibe_to(0.0, &wet);
    ASSERT_EQ(wet.size(), 2u);
    EXPECT_EQ(wet[0].pore, 2);
    EXPECT_DOUBLE_EQ(wet[0].suction, 1.5);
    EXPECT_EQ(wet[1].pore, 1);
    EXPECT_DOUBLE_EQ(wet[1].suction, 1.0);
    EXPECT_EQ(inv.pore_state()[4], S::trapped_air);
    EXPECT_EQ(inv.pore_state()[0], S::air); // the reservoir pore stays air
    EXPECT_DOUBLE_EQ(saturation(inv), 4.0 / 6.0);
    // Drying again: once air re-enters pore 1 it reaches the bubble in pore 4, which joins it.
    inv.drain_to(1.9);
    EXPECT_EQ(inv.pore_state()[4], S::trapped_air);
    inv.drain_to(2.0);
    EXPECT_EQ(inv.pore_state()[1], S::air);
    EXPECT_EQ(inv.pore_state()[4], S::air);
    EXPECT_EQ(inv.pore_state()[5], S::water);
}

// Water trapped in a dead end during drainage joins the water again when imbibition reaches it.
TEST(PnmInvasion, TrappedWaterRejoinsOnImbibition) {
    auto net = graph(5, {{0, 1}, {1, 2}, {1, 3}, {3, 4}}, {1, 2, 5, 0.5}, {0}, {2});
    net.pore_imbibition_pressure = {inf, 0.8, inf, inf, inf};
    Invasion inv(net);
    inv.drain_to(3.0);
    ASSERT_EQ(inv.pore_state()[3], S::trapped_water);
    inv.imbibe_to(0.9);
    EXPECT_EQ(inv.pore_state()[3], S::trapped_water);
    inv.imbibe_to(0.8);
    EXPECT_EQ(inv.pore_state()[1], S::water);
    EXPECT_EQ(inv.pore_state()[3], S::water);
    EXPECT_EQ(inv.pore_state()[4], S::water);
}

TEST(PnmInvasion, BadInput) {
    EXPECT_THROW(Invasion(graph(3, {{0, 1}, {1, 2}}, {1, 2}, {}, {2})), InputError);
    EXPECT_THROW(Invasion(graph(3, {{0, 5}}, {1}, {0}, {2})), InputError);
    EXPECT_THROW(Invasion(graph(3, {{0, 1}}, {1, 2}, {0}, {2})), InputError);
    Invasion inv(graph(3, {{0, 1}, {1, 2}}, {1, 2}, {0}, {2}));
    inv.drain_to(5.0);
    EXPECT_THROW(inv.drain_to(1.0), InputError);
    EXPECT_THROW(inv.imbibe_to(-1.0), InputError);
}

// ---------------------------------------------------------------------------------------------
// A network from a random packing (700 spheres): invariants of any drying/wetting path.

struct Fixture {
    lab::TestPacking packing;
    PoreNetwork network;
    InvasionNetwork graph;
    std::vector<std::uint8_t> counted;
};

const Fixture& fixture() {
    static const Fixture f = [] {
        Fixture x;
        lab::TestPackingOptions o;
        o.count = 700;
        o.porosity = 0.42;
        o.seed = 3;
        o.growth_stages = 8; // a quick packing is enough here
        o.sweeps_per_stage = 20;
        x.packing = lab::generate_test_packing(o);
        x.network = build_pore_network(x.packing.centres, x.packing.radii, x.packing.specimen);
        lab::SwrcSettings s;
        s.air_faces = 1u << top_wall(2);
        s.water_faces = 1u << bottom_wall(2);
        x.graph = lab::invasion_network(x.network, s, x.counted);
        return x;
    }();
    return f;
}

double sr(const Invasion& inv) {
    return degree_of_saturation(inv.pore_state(), fixture().network.pore_volume, fixture().counted);
}

std::vector<double> suction_ladder(double lo, double hi, int n) {
    std::vector<double> s;
    for (int k = 0; k < n; ++k)
        s.push_back(lo * std::pow(hi / lo, k / double(n - 1)));
    return s;
}

TEST(PnmInvasionNetwork, ForwardAndBackwardTrappingAgree) {
    const auto& f = fixture();
    Invasion a(f.graph, true, TrappingAlgorithm::automatic);
    Invasion b(f.graph, true, TrappingAlgorithm::forward);
    std::vector<InvasionEvent> ea, eb;
    a.drain_to(inf, &ea);
    b.drain_to(inf, &eb);
    ASSERT_EQ(ea.size(), eb.size());
    for (std::size_t k = 0; k < ea.size(); ++k) {
        ASSERT_EQ(ea[k].pore, eb[k].pore);
        ASSERT_EQ(ea[k].suction, eb[k].suction);
    }
    EXPECT_TRUE(std::equal(a.pore_state().begin(), a.pore_state().end(), b.pore_state().begin()));
    std::size_t trapped = 0;
    for (auto s : a.pore_state())
        trapped += s == S::trapped_water;
    EXPECT_GT(trapped, 0u) << "the test should exercise trapping";
}

TEST(PnmInvasionNetwork, EventsAndStepsGiveTheSameStates) {
    const auto& f = fixture();
    Invasion events(f.graph);
    std::vector<InvasionEvent> ev;
    events.drain_to(inf, &ev);
    Invasion steps(f.graph);
    std::vector<S> expected(f.network.pore_count(), S::water);
    for (double s : suction_ladder(5e3, 1.2 * events.suction(), 12)) {
        steps.drain_to(s);
        // The event run's state at s: pores drained by events at suction <= s.
        for (std::size_t p = 0; p < expected.size(); ++p)
            if (holds_water(steps.pore_state()[p])) {
                ASSERT_FALSE(events.pore_drainage_suction()[p] <= s) << "pore " << p << " at " << s;
            }
        std::size_t drained = 0;
        for (const auto& e : ev)
            drained += e.suction <= s;
        std::size_t air = 0;
        for (auto st : steps.pore_state())
            air += !holds_water(st);
        ASSERT_EQ(air, drained) << s;
    }
    EXPECT_TRUE(std::equal(steps.pore_state().begin(), steps.pore_state().end(),
                           events.pore_state().begin()));
}

TEST(PnmInvasionNetwork, NeverEnteredBelowTheEntryPressureOfItsThroat) {
    const auto& f = fixture();
    Invasion inv(f.graph);
    for (double s : suction_ladder(5e3, 2e5, 15))
        inv.drain_to(s);
    std::size_t checked = 0;
    for (std::size_t p = 0; p < f.network.pore_count(); ++p) {
        const Index t = inv.pore_entry_throat()[p];
        if (t < 0)
            continue;
        ++checked;
        EXPECT_GE(inv.pore_drainage_suction()[p], f.graph.throat_entry_pressure[t]);
        // It came from a pore that was air.
        const auto [a, b] = f.graph.throat_pores[t];
        const Index other = a == static_cast<Index>(p) ? b : a;
        EXPECT_LE(inv.pore_drainage_suction()[other], inv.pore_drainage_suction()[p]);
    }
    EXPECT_GT(checked, 100u);
    // D3: an air-filled throat joins two air pores; a throat next to water holds water.
    for (std::size_t t = 0; t < f.graph.throat_pores.size(); ++t) {
        const auto [a, b] = f.graph.throat_pores[t];
        if (inv.throat_invaded()[t]) {
            EXPECT_EQ(inv.pore_state()[a], S::air);
            EXPECT_EQ(inv.pore_state()[b], S::air);
            EXPECT_LE(f.graph.throat_entry_pressure[t], inv.suction());
        }
    }
}

TEST(PnmInvasionNetwork, DryingNeverRaisesSaturationAndTrappedWaterStays) {
    const auto& f = fixture();
    Invasion inv(f.graph);
    double previous = sr(inv);
    std::vector<S> before(inv.pore_state().begin(), inv.pore_state().end());
    for (double s : suction_ladder(2e3, 5e5, 40)) {
        inv.drain_to(s);
        const double now = sr(inv);
        EXPECT_LE(now, previous) << s;
        for (std::size_t p = 0; p < before.size(); ++p)
            if (before[p] == S::trapped_water) {
                ASSERT_EQ(inv.pore_state()[p], S::trapped_water);
            }
        previous = now;
        before.assign(inv.pore_state().begin(), inv.pore_state().end());
    }
    EXPECT_GT(previous, 0.0); // residual water is trapped
    // Without trapping all water connected through open throats drains.
    Invasion free(f.graph, false);
    free.drain_to(inf);
    EXPECT_LT(sr(free), previous);
}

TEST(PnmInvasionNetwork, WettingNeverLowersSaturation) {
    const auto& f = fixture();
    Invasion inv(f.graph);
    inv.drain_to(inf);
    double previous = sr(inv);
    auto ladder = suction_ladder(1e2, inv.suction(), 40);
    std::reverse(ladder.begin(), ladder.end());
    for (double s : ladder) {
        inv.imbibe_to(std::min(s, inv.suction()));
        EXPECT_GE(sr(inv), previous) << s;
        previous = sr(inv);
    }
    inv.imbibe_to(0.0);
    EXPECT_GE(sr(inv), previous);
    EXPECT_LT(sr(inv), 1.0); // air is trapped
}

// Main curves on a suction ladder: the drying curve from saturation, then the wetting curve from
// complete drainage back down the ladder.
struct MainLoop {
    std::vector<double> ladder, dry, wet;
};

MainLoop main_loop(bool trapping) {
    const auto& f = fixture();
    Invasion probe(f.graph, trapping);
    probe.drain_to(inf);
    MainLoop m;
    m.ladder = suction_ladder(1e3, probe.suction(), 30);
    m.ladder.back() = probe.suction();
    const std::size_t n = m.ladder.size();
    m.dry.resize(n);
    m.wet.resize(n);
    Invasion inv(f.graph, trapping);
    for (std::size_t k = 0; k < n; ++k) {
        inv.drain_to(m.ladder[k]);
        m.dry[k] = sr(inv);
    }
    for (std::size_t k = n; k-- > 0;) {
        inv.imbibe_to(m.ladder[k]);
        m.wet[k] = sr(inv);
    }
    return m;
}

// Without trapping the state after a path is monotone in the starting state (more air to start
// with, more air after drying or wetting) and a refilled pore cannot drain again at the suction
// that refilled it (P_imb <= P_e of its throats), so every scanning curve lies inside the main
// loop: wetting scans from reversals on the drying curve and drying scans from reversals on the
// wetting curve.
TEST(PnmInvasionNetwork, ScanningCurvesStayInsideTheMainLoop) {
    const auto& f = fixture();
    const MainLoop m = main_loop(false);
    const std::size_t n = m.ladder.size();
    for (std::size_t k = 0; k < n; ++k)
        EXPECT_LE(m.wet[k], m.dry[k]) << k;
    for (std::size_t rev : {n / 4, n / 2, 3 * n / 4}) {
        Invasion a(f.graph, false);
        for (std::size_t k = 0; k <= rev; ++k)
            a.drain_to(m.ladder[k]);
        for (std::size_t k = rev + 1; k-- > 0;) {
            a.imbibe_to(m.ladder[k]);
            EXPECT_LE(sr(a), m.dry[k]) << "wetting scan from " << rev << " at " << k;
            EXPECT_GE(sr(a), m.wet[k]) << "wetting scan from " << rev << " at " << k;
        }
        Invasion b(f.graph, false);
        b.drain_to(inf);
        for (std::size_t k = n; k-- > rev;)
            b.imbibe_to(m.ladder[k]);
        for (std::size_t k = rev; k < n; ++k) {
            b.drain_to(m.ladder[k]);
            EXPECT_LE(sr(b), m.dry[k]) << "drying scan from " << rev << " at " << k;
            EXPECT_GE(sr(b), m.wet[k]) << "drying scan from " << rev << " at " << k;
        }
    }
}

// With trapping, a smaller air cluster is cut off sooner, so the end of a path is no longer
// monotone in its start; what still holds: the loop is closed the right way round, every scan is
// monotone, and a wetting scan never rises above the drying curve it reversed from (air that
// entered at s' <= s cannot be displaced at s).
TEST(PnmInvasionNetwork, ScanningWithTrappingStaysUnderItsDryingCurve) {
    const auto& f = fixture();
    const MainLoop m = main_loop(true);
    const std::size_t n = m.ladder.size();
    for (std::size_t k = 0; k < n; ++k)
        EXPECT_LE(m.wet[k], m.dry[k]) << k;
    EXPECT_LT(m.wet[0], 1.0); // entrapped air
    for (std::size_t rev : {n / 4, n / 2, 3 * n / 4}) {
        Invasion a(f.graph);
        for (std::size_t k = 0; k <= rev; ++k)
            a.drain_to(m.ladder[k]);
        double previous = sr(a);
        for (std::size_t k = rev + 1; k-- > 0;) {
            a.imbibe_to(m.ladder[k]);
            EXPECT_LE(sr(a), m.dry[k]) << "wetting scan from " << rev << " at " << k;
            EXPECT_GE(sr(a), previous);
            previous = sr(a);
        }
        for (std::size_t k = 0; k < n; ++k) {
            a.drain_to(m.ladder[k]);
            EXPECT_LE(sr(a), previous);
            previous = sr(a);
        }
    }
}

} // namespace
} // namespace dempnm::pnm
