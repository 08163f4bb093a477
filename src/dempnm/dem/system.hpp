#pragma once
// The DEM engine: particles, walls, the Verlet pair list with contact history, and the leap-frog
// integrator with local (Cundall) damping. It only sequences the physics; the kernels are pure
// functions (linear_law.hpp) and the measurements free functions (measure.hpp).
#include "dempnm/core/balance.hpp"
#include "dempnm/dem/attraction.hpp"
#include "dempnm/dem/capillary_law.hpp"
#include "dempnm/dem/force_hook.hpp"
#include "dempnm/dem/linear_law.hpp"
#include "dempnm/dem/pair_list.hpp"
#include "dempnm/dem/particles.hpp"
#include "dempnm/dem/walls.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace dempnm::dem {

struct IntegratorParams {
    double local_damping = 0.7;   ///< α of Cundall's local damping [-]
    Vec3 gravity = Vec3::Zero();  ///< [m/s²]
    double density_scale = 1.0;   ///< inertial mass = mass · density_scale [-]
    double timestep_safety = 0.8; ///< dt = safety · min sqrt(m/K) [-]
    double fixed_timestep = 0.0;  ///< > 0: use this dt [s] instead of the automatic one
    int timestep_interval = 100;  ///< steps between automatic timestep updates
    /// Local damping acts on the velocity relative to the affine field
    /// v_ref(x) = damping_strain_rate ∘ (x − damping_origin) (component-wise product: a diagonal
    /// velocity gradient), not on the velocity itself. Zero (the default): the plain velocity.
    /// A specimen sheared at a constant rate moves as a whole; damping its mean motion would be a
    /// drag proportional to the force fluctuations that the boundary, not the contacts, carries
    /// (measured: the platen stress 15 kPa above the contacts' Love–Weber stress at q ≈ 46 kPa).
    /// Set by the driver (lab/triaxial); not state of the System, so checkpoints skip it.
    Vec3 damping_strain_rate = Vec3::Zero();
    Vec3 damping_origin = Vec3::Zero();
};

struct NeighbourParams {
    double skin = 0.0;        ///< Verlet skin [m]; 0: 0.3 × the smallest radius
    int resort_interval = 20; ///< re-sort particles in space every this many list rebuilds
    /// A step with fewer particles + pairs than this (and a list build with fewer particles) runs
    /// on one thread: a parallel region costs microseconds on an idle machine and far more on a
    /// loaded one. A tuning knob, not state: results do not depend on it, so checkpoints skip it.
    std::size_t parallel_min_items = 2048;
};

class System {
  public:
    // --- state (public so that io/ can checkpoint it and lab/ can drive it) ---
    ParticleStore particles;
    std::vector<PlaneWall> planes;
    std::vector<CylinderWall> cylinders;
    PairList pairs;
    /// The contact laws (linear_law.hpp). The pair list caches kn from `contact`: a change of
    /// contact.youngs_modulus is seen at the next step and rebuilds the list.
    ContactParams contact;
    WallContactParams wall_contact;
    IntegratorParams integrator;
    NeighbourParams neighbours;
    /// The capillary attraction at contacts (capillary_law.hpp), off by default; per-particle β in
    /// particles.beta, per-pair values for BetaRule::edge in capillary_pairs. After changing any
    /// of them call refresh_capillary().
    CapillaryParams capillary;
    PairValueTable capillary_pairs;

    std::int64_t step_count = 0;
    double time = 0.0;
    double dt = 0.0;
    std::int64_t rebuild_count = 0;
    std::vector<Vec3> position_at_build; ///< positions at the last Verlet build
    bool list_valid = false;

    // --- running ---
    /// Advance n steps. particles.force and torque hold the last step's resultants afterwards
    /// (the steps before it do not store them).
    void run(std::int64_t n);
    /// One step: forces at x(t), then v(t+dt/2), x(t+dt), walls moved and servoed.
    void step();
    /// Rebuild the Verlet list now (keeps contact history).
    void rebuild_neighbours();
    /// Automatic critical timestep from the current contacts (model-brief §4.4).
    double critical_timestep() const;
    /// Recompute each pair's capillary attraction from `capillary`, particles.beta and
    /// capillary_pairs (or clear it when the force is off). Widening the capillary range
    /// (gap_fraction) also needs a list rebuild, which this requests.
    void refresh_capillary();

    /// Wall-clock seconds spent in each phase of step() while profile_phases is on (not state:
    /// not checkpointed). contacts: pair and wall contacts; hooks: the hooks' compute(), which
    /// runs on one thread inside the contacts phase (beside the pair forces when the step has
    /// more than one thread; on one thread it is not counted in contacts); integrate: the hooks'
    /// forces, the force sums and the update; neighbours: list checks, rebuilds and timestep
    /// updates.
    struct PhaseSeconds {
        double neighbours = 0.0, contacts = 0.0, hooks = 0.0, integrate = 0.0;
    };
    bool profile_phases = false;
    PhaseSeconds phase_seconds;

    void add_hook(ForceHook* hook) { hooks_.push_back(hook); }
    bool has_hook(const ForceHook* hook) const {
        return std::find(hooks_.begin(), hooks_.end(), hook) != hooks_.end();
    }
    void clear_hooks() { hooks_.clear(); }

    /// The attraction table (attraction.hpp): rows applied in order after the contact law, on
    /// every pair, inside the step's parallel region. Adding a row whose name is already in the
    /// table replaces that row. The rows are not owned; their per-pair history is in
    /// pairs.history (checkpointed), their parameters with the layer that sets them.
    void add_attraction(AttractionLaw* law);
    const std::vector<AttractionLaw*>& attractions() const { return attractions_; }
    void clear_attractions() { attractions_.clear(); }

    /// Skin actually used [m]: the Verlet skin plus the capillary reach gap_fraction · r_max.
    double skin() const;
    /// The capillary reach gap_fraction · r_max included in skin() [m].
    double capillary_reach() const;

  private:
    void ensure_list();
    void forces_and_update();
    void compute_wall_contacts(Index p_first, Index p_last);
    void wall_resultants();
    double integrate_range(std::size_t p_first, std::size_t p_last, bool torque_in_ext);
    void update_walls();
    bool needs_rebuild();
    std::vector<ForceHook*> hooks_;
    std::vector<AttractionLaw*> attractions_;
    std::vector<AttractionLaw*> acting_;       ///< the active rows of the current step
    std::vector<Vec3> ext_force_, ext_torque_; ///< wall and hook forces of the current step
    double max_displacement2_ = 0.0;           ///< max |x − x_build|² after the last step
    double skin_cache_ = 0.0;                  ///< skin() of the last build (0: not known yet)
    double reach_cache_ = 0.0;                 ///< capillary_reach() of the last build
    /// The threads' shares of the pair groups (with the wall contacts) and of the particle
    /// update, following their measured speed (not state: results do not depend on them).
    ThreadShares pair_shares_, particle_shares_;
    /// Whether this step stores particles.force and torque (false inside run(n) but for its last
    /// step; not state).
    bool record_resultants_ = true;

  public:
    /// Largest displacement since the last Verlet build squared [m²] (checkpointed).
    double max_displacement2() const { return max_displacement2_; }
    void set_max_displacement2(double v) { max_displacement2_ = v; }
};

/// Contact stiffness used by the engine for a pair.
inline double pair_kn(const System& s, Index a, Index b) {
    return s.contact.normal_stiffness(s.particles.radius[a], s.particles.radius[b]);
}

} // namespace dempnm::dem
