#pragma once
// The hook through which higher layers add forces without dem/ knowing what they are: the capillary
// force at a contact (coupling/) and the pressure of a flexible membrane on boundary particles.
#include "dempnm/core/types.hpp"
#include "dempnm/dem/pair_list.hpp"
#include "dempnm/dem/particles.hpp"

#include <span>

namespace dempnm::dem {

class ForceHook {
  public:
    virtual ~ForceHook() = default;
    /// Add external forces and torques on particles. Called each step before contact forces are
    /// summed; must be deterministic (write each particle's own slot, no reductions across threads).
    virtual void add_particle_forces(const ParticleStore& /*particles*/, std::span<Vec3> /*force*/,
                                     std::span<Vec3> /*torque*/) {}
    /// Add pair forces: `pairs.force[k]` (the force on pairs.i[k]) already holds the contact force
    /// of this step; add to it (the opposite force goes to pairs.j[k]). Pairs in contact have
    /// overlap > 0. Called each step after the contact law, before the sum per particle.
    virtual void add_pair_forces(const ParticleStore& /*particles*/, PairList& /*pairs*/) {}
};

} // namespace dempnm::dem
