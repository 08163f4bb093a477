#pragma once
// The flexible lateral boundary of a triaxial specimen (model-brief §5.2; Kuhn 1995, Cheung &
// O'Sullivan 2008): a surface of triangles through the centres of the boundary particles, taken
// from the regular triangulation that the pore network builds (pnm::lateral_surface: the facets
// between the cells kept and the cells peeled at a cylinder's lateral surface). Each triangle of
// vector area A n pushes each of its three vertex particles with −σ3 A n / 3. Where the surface
// meets a platen, a facet with a platen vertex stands for the strip between its two particles'
// edge (a, b) and the edge's projection on the platen: the quad (a, b, P(b), P(a)), whose force
// −σ3 A n goes half to a and half to b (the particles next to a platen carry the membrane down to
// it). Areas and normals follow the particles every step (the ForceHook); the topology is rebuilt
// by the driver between chunks of steps (maybe_rebuild: every `rebuild_interval` steps, or when a
// vertex has moved more than `rebuild_displacement` mean radii since the last build).
//
// Radius offset (documented in docs/architecture.md): the surface through the centres lies about
// a radius d inside the specimen's real surface. The real surface is taken as the parallel
// surface at distance d = the mean radius of the vertex particles. By Steiner's formula for a
// polyhedral surface offset along its outward normals, area and enclosed volume of the offset
// surface are A_d = A + 2 M d and V_d = V + A d + M d², with M = Σ_e ½ L_e θ_e the integrated mean
// curvature (L_e the length of an interior edge, θ_e its signed exterior dihedral angle). The
// platen edges are not offset (the platens are the real top and bottom). For a cylinder of radius
// R and height H this is exact: A_d = 2π(R+d)H, V_d = π(R+d)²H. The membrane forces are scaled by
// A_d / A so that their total is σ3 A_d (the factor is refreshed between chunks of steps, within
// which A and M change by far less than the stress tolerance), and the membrane's part of the
// Love–Weber stress puts each vertex force at the particle's surface (r_i along the force), so that
// at equilibrium the Love–Weber radial stress over V_d equals σ3 (exactly for a cylinder).
//
// Volume: the divergence theorem with the field F = (x, y, 0)/2 (div F = 1), whose flux through
// the flat platens is zero, so that V = Σ_facets ∫ F·n dA over the lateral surface alone (exact
// for flat triangles: A n · F(centroid)).
//
// Lateral stress (lateral_stress): the radial stress that the membrane's forces as applied (the
// last step's, recomputed at each rebuild) exert on the specimen, Love–Weber-consistent:
// σ_r = −½ (M_xx + M_yy) / V_d with M = Σ_k F_k ⊗ (x_k − a − r_k F̂_k), the forces acting at the
// particle surfaces, a on the specimen axis (cylinders[0]'s). For a closed round surface it equals
// the set pressure; a hole, a missing strip, a wrong offset factor or forces not applied make it
// differ (tests/unit/lab/membrane_test.cpp).
//
// Escape: a particle that is not a corner of the surface and that lies wholly outside the closed
// surface (lateral facets + the platen caps, fanned from the axis) — its innermost point, one
// radius from its centre towards the axis, has the generalised winding number Σ Ω / 4π < ½ — has
// escaped. This is checked before every rebuild (a rebuild wraps the surface
// around the particles again, so an escape must be caught before it) and can be asked for at any
// time (particles_outside). A winding number costs a solid angle per facet, so on a closed
// surface it is computed only for the particles that a lower bound of the surface's distance from
// the axis, per bin of angle and height, cannot place inside (membrane_escape.cpp: exact, about
// 2 ms instead of 1 s per rebuild on 20,258 spheres). Fail-safe: a distant rigid cylinder (the
// System's cylinders[0], velocity-controlled, radius = the largest radial extent + `failsafe_gap`
// largest radii, moved outward at each rebuild); the particles that touch it are counted as escaped
// too (checked between chunks). Closedness: every interior edge of the surface must be shared by
// exactly two facets with opposite directions; `open_edges` counts those that are not (0 for a
// closed surface).
#include "dempnm/core/types.hpp"
#include "dempnm/dem/force_hook.hpp"
#include "dempnm/dem/system.hpp"

#include <array>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace dempnm::lab {

struct MembraneParams {
    double pressure = 10e3;               ///< σ3 [Pa], compression positive
    std::int64_t rebuild_interval = 2000; ///< steps between topology rebuilds (0: never by count)
    double rebuild_displacement = 0.5;    ///< rebuild when a vertex moved more than this × mean r
    double lateral_alpha = 2.0;           ///< peeling test, × the largest radius (pnm)
    double failsafe_gap = 4.0;            ///< fail-safe cylinder beyond the extent, × largest r
    bool radius_offset = true;            ///< correct area and volume for the radius offset
};

/// The membrane's shape now (soil-mechanics sizes, m², m³).
struct MembraneGeometry {
    double centre_area = 0.0;    ///< surface through the centres (strips included)
    double centre_volume = 0.0;  ///< enclosed by it and the platens
    double mean_curvature = 0.0; ///< M = Σ_e ½ L_e θ_e [m]
    double offset = 0.0;         ///< d [m]
    double area = 0.0;           ///< A + 2 M d (or A without the offset correction)
    double volume = 0.0;         ///< V + A d + M d² (or V)
};

class Membrane final : public dem::ForceHook {
  public:
    explicit Membrane(const MembraneParams& p) : p_(p) {}
    Membrane(const Membrane&) = delete;
    Membrane& operator=(const Membrane&) = delete;

    /// Bind to `s` (kept by pointer) with its platens planes[bottom], planes[top]: installs the
    /// fail-safe cylinder as cylinders[0] (replacing any), adds itself as a hook and builds the
    /// topology. Throws NumericalError if the surface cannot be built.
    void attach(dem::System& s, std::size_t bottom, std::size_t top);
    /// Bind to `s` again after loading a checkpoint and load_state (no rebuild). Call once per
    /// System: each call adds the hook.
    void reattach(dem::System& s, std::size_t bottom, std::size_t top);

    /// Rebuild the topology from the current positions.
    void rebuild();
    /// Between chunks: rebuild if the policy says so (returns true then), and count the particles
    /// touching the fail-safe cylinder.
    bool after_chunk();

    /// The hook (dem/force_hook.hpp): the facets' pressure forces on their vertices' particles
    /// at the current positions, then added to the particles of [first, last) (no torque).
    void compute(const dem::ParticleStore& particles) override { compute_forces(particles); }
    void add_particle_forces(std::span<Vec3> force, std::span<Vec3> torque, std::size_t first,
                             std::size_t last) const override;
    bool adds_torque() const override { return false; }

    double pressure() const { return p_.pressure; }
    void set_pressure(double p) { p_.pressure = p; }
    /// The pore water's pull on the membrane, |u_w| × its wetted fraction [Pa] (the pore-pressure
    /// model): the membrane transmits it to the particles, so they are pressed with pressure() +
    /// fluid_gain() × fluid_tension(), and its net lateral stress is what it exerts less the
    /// pull (net_lateral_stress; docs/coupling.md).
    double fluid_tension() const { return fluid_tension_; }
    void set_fluid_tension(double t) { fluid_tension_ = t; }
    /// The factor on the fluid tension in the forces (1 by default): the stress control sets it
    /// to 1 / exerted_fraction(), as it sets the pressure to σ3 / exerted_fraction(), so that the
    /// surface model passes on the whole pull (what the membrane exerts is then σ3 + T, not
    /// σ3 + 0.98 T on a 300-sphere specimen).
    double fluid_gain() const { return fluid_gain_; }
    void set_fluid_gain(double g) { fluid_gain_ = g; }
    /// The water's pull is T over the wetted mantle only: where water touches it the pull is
    /// there, so the particles' fluid forces (particles.fluid_force) have a resultant across the
    /// axis when the mantle is wetted unevenly, and a uniform T cannot take it: nothing would
    /// hold the specimen (the platens are frictionless) and it drifts sideways for ever (measured
    /// on 500 spheres at s = 40 kPa, S_r 0.24: the whole specimen at 0.3–1 m/s, unbalanced-force
    /// ratio 0.05–0.09). Between chunks this sets the first harmonic of the pull, g · (x − a)
    /// (a on the axis), so that the membrane's forces cancel that resultant: the water's pull on
    /// particles and membrane together has none, as for any body of water at rest. 0 without
    /// fluid forces (docs/coupling.md).
    void balance_fluid_resultant();
    /// The gradient g of the pull across the axis [Pa/m] (x, y).
    const std::array<double, 2>& fluid_gradient() const { return fluid_gradient_; }
    const MembraneParams& params() const { return p_; }

    /// Shape from the current positions.
    MembraneGeometry geometry() const;
    /// The area the membrane encloses on a platen (0 bottom, 1 top) [m²]: the polygon of the
    /// strips' edges on that platen, |½ Σ (p × q)·e_z|, grown by the radius offset d as a parallel
    /// polygon, A + L d + π d² (L its perimeter; exact for a convex rim). Under an isotropic
    /// stress a platen carries σ3 × its own rim area: the membrane's rims at the two platens
    /// differ (a specimen is not a perfect cylinder), and the membrane's pressure on the surface
    /// between them has the axial resultant σ3 (A_bottom − A_top) that makes up the difference.
    double platen_area(int which) const;
    /// Σ F_i ⊗ (r_i F̂_i)-style Love–Weber moment of the last step's membrane forces acting at the
    /// particle surfaces [N m], tension positive (divide by the volume for a stress).
    Mat3 love_weber_moment() const;
    /// Σ |F_i| of the last step's vertex forces [N].
    double total_force() const;
    /// Radial stress [Pa, compression positive] exerted by the last step's membrane forces (at
    /// the particle surfaces) over the corrected volume: −½ (M_xx + M_yy) / V_d, M = Σ_k F_k ⊗
    /// (x_k − a − r_k F̂_k), a on the axis of cylinders[0]. Equals the set pressure for a closed
    /// round membrane; lower when the surface has a hole.
    double lateral_stress() const;
    /// The net lateral stress on the specimen [Pa]: lateral_stress() less the pore water's pull
    /// on the membrane, fluid_tension() (the water pulls the membrane inward with T over its
    /// area, so of what the membrane exerts on the particles T is the water's and the rest the
    /// cell pressure's; the Love–Weber fluid stress counts the same T: lab/water_coupling.cpp).
    /// Equal to lateral_stress() without water.
    double net_lateral_stress() const { return lateral_stress() - fluid_tension_; }
    /// lateral_stress() over the pressure its forces were computed with (1 without forces): the
    /// share of the pressure that the surface model passes on to the specimen (1 for a smooth
    /// cylinder; 0.97–0.98 on the rough surfaces of 300–1,000-sphere specimens).
    double exerted_fraction() const;
    /// Stable ids (ascending) of the particles that are not corners of the surface and lie wholly
    /// outside the closed surface (the winding number of their innermost point < ½).
    std::vector<std::int64_t> particles_outside() const;
    /// Generalised winding number of the point `p` about the closed surface (lateral facets and
    /// the platen caps): 1 inside, 0 outside, ½ on it.
    double winding_number(const Vec3& p) const;
    /// Remove every facet that has membrane vertex `k` as a corner: a hole in the membrane, to
    /// build the cases that the measures must catch (tests). The hole stays until a rebuild.
    void puncture(std::size_t k);
    /// The current particle index of membrane vertex `k`.
    std::size_t vertex_particle(std::size_t k) const { return vertex_index_.at(k); }

    std::size_t facet_count() const { return facets_.size(); }
    std::size_t vertex_count() const { return vertex_id_.size(); }
    std::size_t open_edges() const { return open_edges_; }
    std::int64_t rebuilds() const { return rebuilds_; }
    std::size_t escaped_particles() const { return escaped_.size(); }
    /// Largest number of open edges seen at a rebuild.
    std::size_t max_open_edges() const { return max_open_edges_; }

    /// Corners of every facet for output: triangles (3 points) and strips (4 points).
    std::vector<std::vector<Vec3>> facet_polygons() const;

    /// Opaque state for checkpoints (topology, build references, counters) and its restore.
    std::string save_state() const;
    void load_state(const std::string& bytes);

  private:
    /// A facet: corner keys (≥ 0: membrane vertex k; < 0: vertex k projected on platen w,
    /// key −1 − (2k + w), w = 0 bottom, 1 top); 3 corners (triangle) or 4 (strip).
    struct Facet {
        std::array<std::int64_t, 4> corner{};
        int n = 3;
    };
    struct Edge {
        std::int64_t u, v; ///< corner keys, directed as in facet f1
        std::uint32_t f1, f2;
    };
    /// A facet's corners resolved to particle indices for the per-step force: particle index,
    /// membrane vertex, and the platen a corner is projected on (−1: none, 0 bottom, 1 top).
    struct Resolved {
        std::array<std::uint32_t, 4> particle{};
        std::array<std::uint32_t, 4> vertex{};
        std::array<std::int8_t, 4> platen{};
        int n = 3;
    };
    void remap(const dem::ParticleStore& particles);
    /// The membrane forces at the current positions into vertex_force_ (the per-step kernel).
    void compute_forces(const dem::ParticleStore& particles);
    void resolve();
    void refresh_scale();
    Vec3 corner(std::int64_t key, const dem::ParticleStore& particles) const;
    Vec3 facet_area_vector(const Facet& f, const dem::ParticleStore& particles) const;
    void build_edges();
    MembraneGeometry shape(const dem::ParticleStore& particles, std::vector<Vec3>* areas) const;
    void place_failsafe();

    MembraneParams p_;
    dem::System* s_ = nullptr;
    std::size_t bottom_ = 0, top_ = 1;
    std::vector<std::int64_t> vertex_id_;   ///< stable particle id of each vertex
    std::vector<std::size_t> vertex_index_; ///< its current particle index
    std::vector<Vec3> vertex_at_build_;
    std::vector<Facet> facets_;
    std::vector<Edge> edges_;
    std::vector<Vec3> vertex_force_; ///< last step
    std::vector<Resolved> resolved_; ///< facets_ with particle indices (rebuilt by resolve())
    double mean_radius_ = 0.0;
    /// A_d / A of the offset correction, refreshed between chunks (refresh_scale).
    double scale_ = 1.0;
    /// The pressure (+ gain × fluid tension) of the last computed forces (recomputed each step;
    /// saved with them, so that the measures of a loaded state are those of the saved one).
    double force_pressure_ = 0.0;
    /// load_state restored the last step's forces: reattach keeps them instead of computing
    /// forces at the loaded (end-of-step) positions.
    bool forces_loaded_ = false;
    double fluid_tension_ = 0.0;
    double fluid_gain_ = 1.0;
    std::array<double, 2> fluid_gradient_{0.0, 0.0};
    std::size_t open_edges_ = 0, max_open_edges_ = 0;
    std::int64_t rebuilds_ = 0;
    std::int64_t built_at_step_ = 0;
    std::set<std::int64_t> escaped_;
};

} // namespace dempnm::lab
