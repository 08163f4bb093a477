// β of paper Eq. 2 on a hand-made network whose invasion is known: four spheres, three throats
// (facets), one of them invaded by air. The hand count is written out in each expectation.
#include "dempnm/core/error.hpp"
#include "dempnm/coupling/capillary.hpp"

#include <gtest/gtest.h>

using namespace dempnm;
using coupling::ThroatRadius;

namespace {

/// Spheres 0..3; throats t0 = (0,1,2) r 1, t1 = (0,1,3) r 2, t2 = (1,2,3) r 3 (MS-P radii; the
/// inscribed radii are twice those). Air has passed through t1 only.
pnm::PoreNetwork hand_network() {
    pnm::PoreNetwork net;
    net.sphere_count = 4;
    net.throat_vertices = {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}};
    net.throat_pores = {{0, 1}, {1, 2}, {2, 3}};
    net.throat_msp_radius = {1.0, 2.0, 3.0};
    net.throat_inscribed_radius = {2.0, 4.0, 6.0};
    net.throat_equivalent_radius = {1.0, 1.0, 1.0};
    // CSR of the throats around each sphere.
    net.particle_throat_offsets = {0, 2, 5, 7, 9};
    net.particle_throats = {0, 1, /*1:*/ 0, 1, 2, /*2:*/ 0, 2, /*3:*/ 1, 2};
    return net;
}

const std::vector<std::uint8_t> invaded = {0, 1, 0};

} // namespace

TEST(Beta, ParticleBetaIsTheWaterShareOfItsThroatsSquaredRadii) {
    const auto net = hand_network();
    const auto beta = coupling::particle_beta(net, invaded, ThroatRadius::msp, -1.0);
    ASSERT_EQ(beta.size(), 4u);
    EXPECT_DOUBLE_EQ(beta[0], 1.0 / (1.0 + 4.0));             // t0 water, t1 air
    EXPECT_DOUBLE_EQ(beta[1], (1.0 + 9.0) / (1.0 + 4.0 + 9.0)); // t0, t2 water; t1 air
    EXPECT_DOUBLE_EQ(beta[2], 1.0);                            // t0, t2 both water
    EXPECT_DOUBLE_EQ(beta[3], 9.0 / (4.0 + 9.0));              // t1 air, t2 water
    // The radius choice: r_ins doubles every radius, which cancels in the ratio; r_eq all equal.
    const auto ins = coupling::particle_beta(net, invaded, ThroatRadius::inscribed, -1.0);
    EXPECT_DOUBLE_EQ(ins[3], 9.0 / 13.0);
    const auto eq = coupling::particle_beta(net, invaded, ThroatRadius::equivalent, -1.0);
    EXPECT_DOUBLE_EQ(eq[1], 2.0 / 3.0);
    // Saturated: β = 1 everywhere.
    const std::vector<std::uint8_t> none = {0, 0, 0};
    for (double b : coupling::particle_beta(net, none, ThroatRadius::msp, -1.0))
        EXPECT_DOUBLE_EQ(b, 1.0);
}

TEST(Beta, SphereWithoutThroatsTakesTheGivenValue) {
    auto net = hand_network();
    net.sphere_count = 5; // sphere 4 hidden: no throats
    net.particle_throat_offsets.push_back(9);
    const auto beta = coupling::particle_beta(net, invaded, ThroatRadius::msp, 0.25);
    EXPECT_DOUBLE_EQ(beta[4], 0.25);
}

TEST(Beta, EdgeBetaIsTheShareOverTheFacetsOfTheEdge) {
    const auto net = hand_network();
    const std::vector<std::int64_t> ids = {10, 11, 12, 13};
    const auto table = coupling::edge_beta(net, invaded, ThroatRadius::msp, ids);
    auto at = [&](std::int64_t a, std::int64_t b) {
        const double* v = table.find(a, b);
        EXPECT_NE(v, nullptr) << a << "-" << b;
        return v ? *v : -1.0;
    };
    EXPECT_EQ(table.size(), 6u);              // edges 01 02 03 12 13 23
    EXPECT_DOUBLE_EQ(at(10, 11), 1.0 / 5.0);  // t0 (water), t1 (air)
    EXPECT_DOUBLE_EQ(at(11, 10), 1.0 / 5.0);  // either order
    EXPECT_DOUBLE_EQ(at(10, 12), 1.0);        // t0
    EXPECT_DOUBLE_EQ(at(10, 13), 0.0);        // t1 only
    EXPECT_DOUBLE_EQ(at(11, 12), 1.0);        // t0, t2
    EXPECT_DOUBLE_EQ(at(11, 13), 9.0 / 13.0); // t1, t2
    EXPECT_DOUBLE_EQ(at(12, 13), 1.0);        // t2
    EXPECT_EQ(table.find(10, 99), nullptr);
}

TEST(Beta, ParsersNameTheKeyAndTheChoices) {
    EXPECT_EQ(coupling::parse_beta_rule("edge", "k"), dem::BetaRule::edge);
    EXPECT_EQ(coupling::parse_throat_radius("inscribed", "k"), ThroatRadius::inscribed);
    try {
        coupling::parse_beta_rule("largest", "coupling.beta_rule");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("coupling.beta_rule = 'largest'"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("'smaller'"), std::string::npos);
    }
}
