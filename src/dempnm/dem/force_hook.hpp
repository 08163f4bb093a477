#pragma once
// The hook through which higher layers add particle forces without dem/ knowing what they are:
// the pressure of a flexible membrane on boundary particles (lab/boundary/membrane). Pair
// attractions are rows of the attraction table instead (attraction.hpp), which run inside the
// parallel step and keep their per-pair history in the pair list.
//
// A step calls a hook in two parts. compute() runs once, on one thread of the step's team, while
// the other threads compute the pair and wall contacts, so a hook costs a multi-threaded step
// nothing but what the balance of the threads' shares takes back (core/balance.hpp). Then, once
// every contact is done, each thread adds the hook's forces on its own run of particles, in hook
// order after the wall contacts: the same sums, in the same order, whatever the thread count.
#include "dempnm/core/types.hpp"
#include "dempnm/dem/particles.hpp"

#include <cstddef>
#include <span>

namespace dempnm::dem {

class ForceHook {
  public:
    virtual ~ForceHook() = default;
    /// This step's forces, from the particles' state at the start of the step (and the walls'
    /// positions). Called once a step, concurrently with the contacts: it may read the particles
    /// and the walls, but nothing the contacts write (the pair list, the wall contacts, the
    /// particles' force sums). Deterministic. An exception thrown here ends the step before the
    /// update and is rethrown by System::step.
    virtual void compute(const ParticleStore& particles) = 0;
    /// Add the forces and torques of the last compute() on the particles [first, last) to
    /// `force` and `torque` (indexed by particle). Called by each thread for its own run; the
    /// runs cover every particle once. Writes nothing outside [first, last).
    virtual void add_particle_forces(std::span<Vec3> force, std::span<Vec3> torque,
                                     std::size_t first, std::size_t last) const = 0;
    /// Whether add_particle_forces may add torques (if not, the update skips the torque sums).
    virtual bool adds_torque() const { return true; }
};

} // namespace dempnm::dem
