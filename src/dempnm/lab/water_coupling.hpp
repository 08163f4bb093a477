#pragma once
// The triaxial test's water (issue 9 for issue 10): the capillary coupling of a specimen at
// constant suction behind the triaxial driver's WaterCoupling interface.
#include "dempnm/coupling/capillary.hpp"
#include "dempnm/lab/triaxial.hpp"

#include <functional>

namespace dempnm::lab {

/// The network figures of a coupling (builds, their cost, pores, air and trapped water) as JSON,
/// for every summary that reports them.
io::JsonObject network_json(const coupling::WaterFigures& f);
/// The pendular bridges' figures (acting now, formed, ruptured, …) as JSON; "enabled": false
/// when the coupling has none.
io::JsonObject bridges_json(const coupling::CapillaryCoupling& water);

class CapillaryWater : public WaterCoupling {
  public:
    /// `outline` gives the specimen's outline for its pore network at any time.
    CapillaryWater(coupling::CouplingOptions options,
                   std::function<pnm::Specimen(const dem::System&)> outline)
        : water_(std::move(options)), outline_(std::move(outline)) {}
    void attach(dem::System& s) override { water_.update(s, outline_(s), 0.0); }
    void after_chunk(dem::System& s, double axial_strain) override {
        water_.maybe_update(s, outline_(s), axial_strain);
    }
    Mat3 capillary_stress(const dem::System& s, double volume) const override;
    Mat3 water_stress(const dem::System& s, double volume) const override;
    double suction() const override { return water_.options().suction; }
    double degree_of_saturation() const override { return water_.figures().degree_of_saturation; }
    double mean_beta() const override { return water_.figures().mean_beta; }
    void report(io::JsonObject& into) const override;
    std::string save_state() const override { return water_.save_state(); }
    void load_state(const std::string& bytes, dem::System& s) override {
        water_.load_state(bytes);
        water_.restore_network(s);
    }
    double lateral_fluid_tension() const override {
        return water_.options().lateral_pull_on_cylinder
                   ? 0.0
                   : water_.figures().face_tension[coupling::lateral_face];
    }
    const coupling::CapillaryCoupling& coupling() const { return water_; }

  private:
    coupling::CapillaryCoupling water_;
    std::function<pnm::Specimen(const dem::System&)> outline_;
};

} // namespace dempnm::lab
