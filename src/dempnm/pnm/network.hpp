#pragma once
// PoreNetwork: the pore network of a sphere packing, extracted by the regular (weighted Delaunay)
// triangulation of the sphere centres with weights r² (model-brief §1). Pores are the cells,
// throats the facets shared by two pores; arrays are structs of arrays indexed by pore, throat and
// particle (the sphere's index in the input), like OpenPNM's pore.* / throat.* but typed.
//
// Boundaries (docs/pnm.md): a box specimen has six planar walls, a cylindrical specimen two
// platens. A wall enters the triangulation as a huge sphere behind it (YADE), and the geometry of
// the pores touching it is computed in the limit of an infinite sphere: the wall plane itself. A
// cylinder's lateral boundary is the packing's own surface: cells are peeled from the convex hull
// inwards while their orthocentre lies outside the cylinder or their orthogonal sphere is larger
// than `lateral_alpha` × the largest radius (an alpha-shape-like test), which removes the flat hull
// slivers. Pores touching a wall or the peeled surface are flagged in `pore_boundary`.
#include "dempnm/core/types.hpp"
#include "dempnm/pnm/geometry.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace dempnm::pnm {

enum class SpecimenShape { box, cylinder };

/// Faces of the specimen boundary as bits of a mask. Walls are numbered like the bits:
/// 0 x_min, 1 x_max, 2 y_min, 3 y_max, 4 z_min, 5 z_max; bit 6 is a cylinder's lateral surface.
enum BoundaryFace : std::uint8_t {
    face_x_min = 1u << 0,
    face_x_max = 1u << 1,
    face_y_min = 1u << 2,
    face_y_max = 1u << 3,
    face_z_min = 1u << 4,
    face_z_max = 1u << 5,
    face_lateral = 1u << 6,
};
inline constexpr int wall_count = 6;
/// Wall index of the bottom (min along `axis`) and top (max) faces.
inline int bottom_wall(int axis) {
    return 2 * axis;
}
inline int top_wall(int axis) {
    return 2 * axis + 1;
}
/// Bits of the faces other than top and bottom: the four side walls of a box, or a cylinder's
/// lateral surface.
std::uint8_t side_faces(int axis);
/// "x_min", ..., "z_max", "lateral".
std::string face_name(int bit_index);

/// The specimen's outline.
struct Specimen {
    SpecimenShape shape = SpecimenShape::box;
    int axis = 2; ///< vertical axis: 0 x, 1 y, 2 z; top = its max
    Vec3 box_min = Vec3::Zero();
    Vec3 box_max = Vec3::Ones();
    /// Cylinder: axis `axis` through the point (centre[0], centre[1]) in the coordinates
    /// ((axis+1) mod 3, (axis+2) mod 3); radius; extent along the axis.
    std::array<double, 2> centre{0.0, 0.0};
    double radius = 0.0;
    double axial_min = 0.0, axial_max = 0.0;

    double volume() const;
    /// Bits of the walls this specimen has (six for a box, two platens for a cylinder).
    std::uint8_t wall_mask() const;
    /// The plane of wall w (normal into the specimen).
    WallPlane wall(int w) const;
    /// Radial distance of x from a cylinder's axis.
    double radial_distance(const Vec3& x) const;
    /// Largest extent (box edge; cylinder diameter or height) [m].
    double size() const;
    /// Whether a cylinder holds x, up to `tolerance_fraction` × size() beyond its surface (so that
    /// a point computed to lie on a platen or the mantle counts as inside whatever the rounding).
    bool cylinder_holds(const Vec3& x, double tolerance_fraction = 1e-9) const;
};

enum class EntryPressureMethod {
    msp,      ///< Mayer–Stowe–Princen, P_e = γ / r_MSP (default, YADE entryPressureMethod 1)
    inscribed ///< inscribed circle, P_e = 2 γ cos θ / r_ins
};

struct NetworkOptions {
    double surface_tension = 0.0728; ///< γ [N/m], water at 20 °C
    double contact_angle = 0.0;      ///< θ [rad]; MS-P needs θ = 0
    EntryPressureMethod entry_pressure = EntryPressureMethod::msp;
    /// Cylinder peeling: largest orthogonal-sphere radius kept at the surface, × the largest
    /// radius.
    double lateral_alpha = 2.0;
    /// A wall's fictitious sphere has radius far_factor × the specimen size.
    double far_factor = 1e4;
};

struct NetworkStats {
    double triangulation_seconds = 0.0;
    double geometry_seconds = 0.0;
    std::size_t finite_cells = 0;       ///< cells of the triangulation
    std::size_t dropped_cells = 0;      ///< cells outside the specimen (peeled, or spanning it)
    std::size_t closed_throats = 0;     ///< throats without an inscribed circle (P_e = ∞)
    std::size_t clamped_pores = 0;      ///< pores whose computed volume was negative
    double clamped_volume = 0.0;        ///< volume added by clamping those to 0 [m³]
    std::size_t protruding_spheres = 0; ///< spheres crossing a wall plane
};

/// Vertex id of a pore or throat: a particle index (≥ 0) or −1 − w for wall w.
inline bool is_wall_vertex(Index v) {
    return v < 0;
}
inline int wall_of_vertex(Index v) {
    return -1 - v;
}

struct PoreNetwork {
    Specimen specimen;
    std::size_t sphere_count = 0;
    std::vector<std::uint8_t> sphere_hidden; ///< 1 if the triangulation hides the sphere
    std::size_t hidden_sphere_count = 0;
    double solid_volume = 0.0; ///< Σ 4/3 π r³ over all spheres [m³]

    // Pores (cells). Vertices in the cell's (positive) orientation.
    std::vector<std::array<Index, 4>> pore_vertices;
    std::vector<double> pore_volume;           ///< void volume, ≥ 0 [m³]
    std::vector<double> pore_region_volume;    ///< volume of the pore's region (solid + void) [m³]
    std::vector<double> pore_inscribed_radius; ///< pore-body radius R_b [m] (0 if none)
    std::vector<Vec3> pore_centre;             ///< a point inside the region (for output)
    std::vector<std::uint8_t> pore_boundary;   ///< BoundaryFace bits; 0 for interior pores
    std::vector<std::array<Index, 4>> pore_throats; ///< throat across facet j, or −1

    // Throats (facets between two pores).
    std::vector<std::array<Index, 2>> throat_pores;
    std::vector<std::array<Index, 3>> throat_vertices;
    std::vector<double> throat_area;              ///< facet (section) area [m²]
    std::vector<double> throat_void_area;         ///< void area of the section [m²]
    std::vector<double> throat_inscribed_radius;  ///< r_ins [m] (0 if none: closed)
    std::vector<double> throat_equivalent_radius; ///< r_eq [m]
    std::vector<double> throat_msp_radius;        ///< r_MSP [m]
    std::vector<double> throat_entry_pressure;    ///< drainage entry pressure P_e [Pa]

    /// Throats around each particle (all facets having it as a vertex), CSR:
    /// particle_throats[particle_throat_offsets[i] .. particle_throat_offsets[i+1]).
    std::vector<Index> particle_throat_offsets, particle_throats;
    /// Pores around each particle (cells having it as a vertex), CSR.
    std::vector<Index> particle_pore_offsets, particle_pores;

    NetworkStats stats;

    std::size_t pore_count() const { return pore_volume.size(); }
    std::size_t throat_count() const { return throat_pores.size(); }
    std::size_t boundary_pore_count() const;
    std::span<const Index> throats_of_particle(Index i) const {
        return {particle_throats.data() + particle_throat_offsets[i],
                particle_throats.data() + particle_throat_offsets[i + 1]};
    }
    std::span<const Index> pores_of_particle(Index i) const {
        return {particle_pores.data() + particle_pore_offsets[i],
                particle_pores.data() + particle_pore_offsets[i + 1]};
    }
    /// Σ V_pore / Σ V_region over the pores selected (all, or the interior ones).
    double porosity(bool interior_only) const;
};

/// The bounding box of the spheres' surfaces (a default specimen when none is given).
Specimen bounding_box(std::span<const Vec3> centres, std::span<const double> radii, int axis);

/// Entry pressure of a throat from its radii with the chosen method (∞ for a closed throat).
double throat_entry_pressure(const NetworkOptions& options, double r_msp, double r_ins);

/// Build the network. Throws InputError for bad input: sizes differ, fewer than four spheres, a
/// non-finite or non-positive radius, a non-finite centre, a centre outside the specimen,
/// centres spanning fewer than three dimensions, or an invalid specimen/option.
PoreNetwork build_pore_network(std::span<const Vec3> centres, std::span<const double> radii,
                               const Specimen& specimen, const NetworkOptions& options = {});

/// The lateral surface of a cylindrical specimen (the flexible membrane of a triaxial test): the
/// facets between the cells kept by the peeling above and the peeled (or infinite) ones, each
/// oriented outward (counter-clockwise seen from outside, for the cells' positive orientation).
/// Vertex ids as in PoreNetwork: a sphere index, or −1 − w for platen w; a facet has at most one
/// platen vertex (it then stands for the strip between its sphere edge and the platen). Only the
/// triangulation and the peeling are computed, not the pore geometry. Throws InputError like
/// build_pore_network, and for a box specimen.
std::vector<std::array<Index, 3>> lateral_surface(std::span<const Vec3> centres,
                                                  std::span<const double> radii,
                                                  const Specimen& specimen,
                                                  const NetworkOptions& options = {});

} // namespace dempnm::pnm
