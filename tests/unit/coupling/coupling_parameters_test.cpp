// The coupling's case keys (coupling/coupling_parameters): the contact angle reaches the network
// and the bridges' fluid in radians, and the combination the entry pressure cannot honour is
// refused with an error that names the key, the value and what to set instead.
#include "dempnm/core/error.hpp"
#include "dempnm/coupling/coupling_parameters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace dempnm {
namespace {

ParamSet coupling_case() {
    return ParamSet(coupling::coupling_schema());
}

TEST(CouplingParameters, ContactAngleDefaultsToZeroAndReachesTheNetworkInRadians) {
    ParamSet p = coupling_case();
    EXPECT_EQ(coupling::coupling_options(p).network.contact_angle, 0.0);
    p.set_text("coupling.entry_pressure", "inscribed", "test");
    p.set_number("coupling.contact_angle_deg", 30.0, "test");
    EXPECT_NEAR(coupling::coupling_options(p).network.contact_angle, pi / 6.0, 1e-15);
}

TEST(CouplingParameters, ContactAngleWithTheMspEntryPressureIsRefused) {
    ParamSet p = coupling_case();
    p.set_number("coupling.contact_angle_deg", 30.0, "test");
    try {
        (void)coupling::coupling_options(p);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("coupling.contact_angle_deg"), std::string::npos) << m;
        EXPECT_NE(m.find("coupling.entry_pressure = \"inscribed\""), std::string::npos) << m;
    }
}

TEST(CouplingParameters, ContactAngleOutOfRangeIsRefused) {
    ParamSet p = coupling_case();
    EXPECT_THROW(p.set_number("coupling.contact_angle_deg", 90.0, "test"), InputError);
    EXPECT_THROW(p.set_number("coupling.contact_angle_deg", std::nan(""), "test"), InputError);
}

} // namespace
} // namespace dempnm
