// SWRC curve points from invasion events (lab/swrc append_event_points): events whose suctions
// differ only by rounding make one curve point (one swrc.csv row), distinct suctions make one
// point each, and the degree of saturation after each point is the water left / pore volume.
#include "dempnm/lab/swrc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace dempnm;
using namespace dempnm::lab;

namespace {

pnm::InvasionEvent event(Index pore, double suction) {
    pnm::InvasionEvent e;
    e.pore = pore;
    e.suction = suction;
    e.threshold = suction;
    return e;
}

TEST(SwrcPoints, SuctionsDifferingByRoundingMakeOneRow) {
    const std::vector<double> volume = {1.0, 1.0, 1.0, 1.0};
    const std::vector<std::uint8_t> counted = {1, 1, 1, 1};
    double water = 4.0, water_all = 4.0;
    std::size_t air = 0;
    SwrcPoint start;
    start.suction = 0.0;
    std::vector<SwrcPoint> curve = {start};
    const double s = 1234.5678;
    // Two throats of the same radius give 2γ/r to within an ulp or two: the same suction.
    const double s_ulp = std::nextafter(s, 2 * s);
    const double s_ulps = s * (1.0 + 8e-16);
    const std::vector<pnm::InvasionEvent> first = {event(0, s), event(1, s_ulp)};
    append_event_points(first, true, volume, counted, 4.0, 4.0, water, water_all, air, start,
                        curve);
    ASSERT_EQ(curve.size(), 2u);
    EXPECT_TRUE(same_suction(curve[1].suction, s));
    EXPECT_DOUBLE_EQ(curve[1].degree_of_saturation, 0.5);
    EXPECT_EQ(curve[1].air_pores, 2u);
    // A later batch at that suction up to rounding updates the last row; a distinct suction
    // (one part in a million higher) is a new row.
    const std::vector<pnm::InvasionEvent> second = {event(2, s_ulps), event(3, s * (1.0 + 1e-6))};
    append_event_points(second, true, volume, counted, 4.0, 4.0, water, water_all, air,
                        curve.back(), curve);
    ASSERT_EQ(curve.size(), 3u);
    EXPECT_DOUBLE_EQ(curve[1].degree_of_saturation, 0.25);
    EXPECT_EQ(curve[2].suction, s * (1.0 + 1e-6));
    EXPECT_DOUBLE_EQ(curve[2].degree_of_saturation, 0.0);
    EXPECT_EQ(curve[2].air_pores, 4u);
    for (std::size_t k = 1; k < curve.size(); ++k)
        EXPECT_FALSE(same_suction(curve[k].suction, curve[k - 1].suction)) << "row " << k;
}

TEST(SwrcPoints, SameSuctionIsRelative) {
    EXPECT_TRUE(same_suction(0.0, 0.0));
    EXPECT_TRUE(same_suction(1e5, 1e5 * (1 + 1e-12)));
    EXPECT_FALSE(same_suction(1e5, 1e5 * (1 + 1e-8)));
    EXPECT_FALSE(same_suction(0.0, 1e-300));
    EXPECT_TRUE(same_suction(1e-3, std::nextafter(1e-3, 1.0)));
}

} // namespace
