#pragma once
// The stages that preparation, wetting and the triaxial test share (house notes §4), as free
// functions over a SpecimenBoundary (mould, walls or membrane):
//   run_chunks             advance in chunks of steps, calling back after each, until done,
//                          checking the step budget;
//   servo_to_equilibrium   servo the boundary to a stress state and relax until the
//                          unbalanced-force ratio is below a threshold with the stresses on
//                          target (and the volume steady);
//   check_step_budget      the budget check with a message naming the stage and the state.
// After every chunk the boundary's after_chunk runs (membrane rebuild policy, loaded areas), then
// the caller's observer. Everything is deterministic: the same System gives the same steps.
#include "dempnm/dem/system.hpp"
#include "dempnm/lab/boundary/specimen_boundary.hpp"

#include <cstdint>
#include <functional>
#include <string>

namespace dempnm::lab {

/// Every contact stiffness (particle E, wall kn) and the stored shear springs (the same elastic
/// displacement) times `factor` (the lab tests' stiffness_scale; nothing when it is 1): a
/// following equilibrium stage brings the specimen to rest at its new, larger overlaps.
void scale_contact_stiffness(dem::System& s, double factor);

/// Throws NumericalError "<stage>: step limit <max_steps> reached (<state>)" when
/// s.step_count > max_steps.
void check_step_budget(const dem::System& s, std::int64_t max_steps, const std::string& stage,
                       const std::string& state);

/// Called after each chunk; returns true when the stage is done.
using ChunkCallback = std::function<bool(dem::System&)>;

/// Run chunks of `chunk` steps; after each: boundary.after_chunk, then `done`; stops when it
/// returns true. Checks the budget (max_steps, total step count) after each chunk. Returns the
/// number of steps run.
std::int64_t run_chunks(dem::System& s, const SpecimenBoundary& boundary, std::int64_t chunk,
                        std::int64_t max_steps, const std::string& stage,
                        const ChunkCallback& done);

struct EquilibriumTarget {
    double axial_stress = 0.0;            ///< [Pa] compression positive
    double lateral_stress = 0.0;          ///< [Pa]
    double stress_tolerance = 0.0;        ///< allowed |stress − target| [Pa]
    double unbalanced_force_ratio = 1e-3; ///< below this
    double volume_tolerance = 1e-4;       ///< relative volume change over `steady_chunks`
    int steady_chunks = 10;
    double max_strain_rate = 100.0; ///< cap of the servo speeds [1/s]
    /// > 0: the stage ends after this many steps even if not in equilibrium (reached = false).
    std::int64_t max_stage_steps = 0;
};

struct EquilibriumReport {
    std::int64_t steps = 0;
    double axial_stress = 0.0, lateral_stress = 0.0, unbalanced_force_ratio = 0.0, volume = 0.0;
    double bottom_axial_stress = 0.0; ///< the fixed bottom platen's stress [Pa]
    bool reached = false; ///< the equilibrium criteria held (false: max_stage_steps ended it)
};

/// Called after every chunk of servo_to_equilibrium with the current report.
using EquilibriumObserver = std::function<void(const dem::System&, const EquilibriumReport&)>;

/// Servo the boundary to `target` and run until the stresses are on target, the unbalanced-force
/// ratio is below the threshold and the volume is steady. "On target" holds for both platens:
/// the servo drives the top one, and the fixed bottom one must carry the same stress (a mean
/// unbalanced-force ratio of a few 1e-3 still allowed a specimen whose bottom platen carried 7 %
/// less than its top one, 500 spheres under the membrane). `observe` (may be empty) is called
/// after every chunk with the current report. `update` (may be empty) runs after every chunk
/// before the servo and the measures: the water coupling's network update policy and fluid
/// refresh, so that a wetting stage relaxes under the forces of the current geometry.
EquilibriumReport servo_to_equilibrium(dem::System& s, const SpecimenBoundary& boundary,
                                       const EquilibriumTarget& target, std::int64_t chunk,
                                       std::int64_t max_steps, const std::string& stage,
                                       const EquilibriumObserver& observe,
                                       const std::function<void(dem::System&)>& update = {});

} // namespace dempnm::lab
