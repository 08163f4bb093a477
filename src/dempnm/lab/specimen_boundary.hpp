#pragma once
// The boundary of a specimen as one type: two named platens (bottom, top: planes[0], planes[1] of
// the System, as `dempnm prepare` lays them out) and a lateral boundary that is a rigid mould
// (cylinders[0]), four side walls (planes[2..5]: −x, +x, −y, +y) or a flexible membrane
// (coupling::Membrane, with cylinders[0] as its distant fail-safe). It answers the questions the
// stages ask (height, volume, cross-section, axial and lateral stress), keeps the walls' loaded
// areas current, servoes the boundary to a stress state, and hands the pore network its outline
// as a typed value (network_outline). Signs: soil mechanics, compression positive.
#include "dempnm/coupling/membrane.hpp"
#include "dempnm/dem/system.hpp"
#include "dempnm/pnm/network.hpp"

namespace dempnm::lab {

enum class LateralBoundary { mould, walls, membrane };

class SpecimenBoundary {
  public:
    /// The rigid boundary of a System laid out by `dempnm prepare`: a mould if it has a
    /// cylinder, otherwise four side walls. Throws InputError if the walls are not laid out so.
    static SpecimenBoundary rigid(const dem::System& s);
    /// Platens planes[0], planes[1] and the membrane `m` (attached to the same System).
    static SpecimenBoundary flexible(coupling::Membrane& m);

    LateralBoundary lateral() const { return lateral_; }
    static constexpr std::size_t bottom = 0, top = 1;
    coupling::Membrane* membrane() const { return membrane_; }

    double height(const dem::System& s) const;
    /// Enclosed volume [m³]: mould π R² H, walls wx wy H, membrane its corrected volume.
    double volume(const dem::System& s) const;
    /// Current cross-section [m²]: mould π R², walls wx wy, membrane V / H.
    double cross_section(const dem::System& s) const;
    /// Top platen stress [Pa] (its loaded area must be current: update_areas).
    double axial_stress(const dem::System& s) const;
    /// Mould stress, mean of the side walls, or the radial stress that the membrane's forces on
    /// the particles exert less the pore water's pull on it (coupling::Membrane::
    /// net_lateral_stress; not its set pressure) [Pa]: the net stress, as the walls'.
    double lateral_stress(const dem::System& s) const;

    /// Set the walls' loaded areas (servo targets, stresses) from the current geometry.
    void update_areas(dem::System& s) const;
    /// Servo the top platen to `axial` and the lateral boundary to `lateral` [Pa] (the membrane
    /// takes it as its pressure), at most at `max_strain_rate` × the specimen's size per second.
    /// The bottom platen is held still.
    void servo(dem::System& s, double axial, double lateral, double max_strain_rate) const;
    /// After each chunk of steps: the membrane's rebuild policy and fail-safe count, then areas.
    void after_chunk(dem::System& s) const;

    /// The outline for the pore network: a cylinder (mould; membrane: the radius enclosing every
    /// particle) or a box between the platens.
    pnm::Specimen network_outline(const dem::System& s) const;

  private:
    LateralBoundary lateral_ = LateralBoundary::mould;
    coupling::Membrane* membrane_ = nullptr;
};

} // namespace dempnm::lab
