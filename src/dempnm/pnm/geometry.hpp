#pragma once
// Pore-scale geometry of a regular-triangulation pore network: pure functions of sphere centres,
// radii and wall planes, each with its formula and source in the comment line above it.
//
// Model (docs/pnm.md): every tetrahedron of the regular (weighted Delaunay) triangulation of the
// sphere centres is a pore; every facet shared by two tetrahedra is a throat. Planar walls enter
// as "spheres at infinity": in a pore region a wall vertex is replaced by the projections of the
// real vertices onto the wall, so a pore touching one wall is a truncated prism, a pore on a box
// edge or corner a box-like region (model-brief §1.1, YADE's fictitious spheres in the limit).
//
// Throat cross-sections are planar: a triangle of three sphere centres, or for throats on a wall
// the trapezoid (two spheres, the wall) or the corner rectangle (one sphere, two perpendicular
// walls). The Mayer–Stowe–Princen entry radius is computed for all three shapes with the same
// force balance (model-brief §1.4), a wall being a solid line.
#include "dempnm/core/types.hpp"

#include <array>
#include <span>

namespace dempnm::pnm {

using Vec2 = Eigen::Vector2d;

/// A plane wall n·x = offset with unit normal n pointing into the specimen.
struct WallPlane {
    Vec3 normal = Vec3::UnitZ();
    double offset = 0.0;
    /// Signed distance of x from the wall, positive inside the specimen.
    double distance(const Vec3& x) const { return normal.dot(x) - offset; }
    /// Orthogonal projection of x onto the wall.
    Vec3 project(const Vec3& x) const { return x - distance(x) * normal; }
};

// ------------------------------------------------------------------------------------------------
// Tetrahedra and solid angles

// V = ((b − a) × (c − a))·(d − a) / 6, signed: positive for a positively oriented tetrahedron.
double tetrahedron_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// tan(Ω/2) = a·(b×c) / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|), Ω = 2·atan2(num, den)
// (Van Oosterom & Strackee 1983; atan2 keeps Ω > π right, model-brief §1.2 D14). a, b, c are the
// edge vectors from the apex, any length; Ω is signed like the triple product a·(b×c).
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c);

// V_s = Ω r³ / 3: the spherical sector of a sphere of radius r inside a corner of solid angle Ω.
double spherical_sector_volume(double solid_angle, double radius);

// V_pore = |V_cell| − Σ_i Ω_i r_i³/3 (YADE Network::volumeSolidPore; not clamped): pore volume of
// the tetrahedron of four spheres, each sphere's part inside it taken as the cone sector at its
// centre.
double tetrahedron_pore_volume(const std::array<Vec3, 4>& centres,
                               const std::array<double, 4>& radii);

/// One vertex of a pore region: a sphere (centre, radius) or a wall plane.
struct RegionVertex {
    bool is_wall = false;
    Vec3 centre = Vec3::Zero(); ///< sphere centre (spheres)
    double radius = 0.0;        ///< sphere radius (spheres)
    WallPlane wall{};           ///< the wall (walls)
};

/// Signed volume of the pore region of a triangulation cell whose vertices (in the cell's order)
/// are spheres and at most three mutually perpendicular walls: the tetrahedron (no wall), the
/// truncated prism between the sphere triangle and its projection (one wall), the region between
/// a sphere pair and a box edge (two walls) or the box between a sphere centre and a corner
/// (three walls). Positive for positively oriented cells (CGAL's convention with the walls' huge
/// spheres far behind the walls); the regions of all cells tile the specimen exactly.
double region_volume(const std::array<RegionVertex, 4>& cell);

/// Solid angle of the corner of the pore region at sphere vertex `i` of `cell` (edges towards the
/// other spheres and, for a wall, along −n): signed like the region volume.
double region_solid_angle(const std::array<RegionVertex, 4>& cell, int i);

// ------------------------------------------------------------------------------------------------
// Tangent spheres and circles (inscribed radii), orthocentres

// Smallest positive root of a x² + b x + c = 0 (stable form q = −(b + sign(b)√D)/2, roots q/a,
// c/q); NaN if there is none.
double smallest_positive_root(double a, double b, double c);

// Pore-body inscribed radius R_b: the sphere tangent to the cell's four spheres (|x − p_i| = r_i +
// R) and walls (n·x − d = R); subtracting one sphere's equation makes the rest linear in x, so x =
// u + vR and the remaining equation is a quadratic in R (3-D analogue of the throat r_ins; replaces
// YADE's Cayley–Menger stepping, model-brief §1.5). NaN if no positive root exists.
double pore_body_radius(const std::array<RegionVertex, 4>& cell);

/// Orthocentre of the cell: the point of equal power |x − p|² − r² with respect to its spheres,
/// lying on its walls; `ortho_radius2` receives the power there (the orthogonal sphere's radius²).
/// Returns false if the system is singular (a flat cell).
bool orthocentre(const std::array<RegionVertex, 4>& cell, Vec3& centre, double& ortho_radius2);

// ------------------------------------------------------------------------------------------------
// Throat cross-sections

/// The planar cross-section of a throat: three "solids" in cyclic order round a convex polygon,
/// each a circle (a sphere cut through its centre) or a line (a wall). Shapes: three circles
/// (triangle of centres), two circles and a line (trapezoid: centres and their feet on the wall),
/// one circle and two perpendicular lines (rectangle: centre, feet, wall corner).
struct ThroatSection {
    struct Solid {
        bool is_line = false;
        Vec2 centre = Vec2::Zero(); ///< circle centre
        double radius = 0.0;        ///< circle radius
        Vec2 normal = Vec2::Zero(); ///< line: unit normal into the void
        double offset = 0.0;        ///< line: points x with normal·x = offset
        double corner_angle = 0.0;  ///< circle: interior angle of the polygon at its centre
        double length = 0.0;        ///< line: length of its polygon edge
    };
    std::array<Solid, 3> solids{};
    double area = 0.0; ///< polygon area (the facet area)
};

/// Section of a facet through three sphere centres (model-brief §1.3).
ThroatSection throat_section(const Vec3& a, const Vec3& b, const Vec3& c, double ra, double rb,
                             double rc);
/// Section of a wall facet: the plane through two sphere centres normal to the wall.
ThroatSection throat_section(const Vec3& a, const Vec3& b, double ra, double rb,
                             const WallPlane& wall);
/// Section of a facet of one sphere and two perpendicular walls: the plane through the centre
/// normal to the walls' common edge.
ThroatSection throat_section(const Vec3& a, double ra, const WallPlane& wall1,
                             const WallPlane& wall2);

// A_f = |S| − Σ_i ½ r_i² α_i: void (fluid) area of the section, sphere sectors removed
// (YADE FlowBoundingSphere facetSphereCrossSections / facetFluidSurfacesRatio).
double throat_void_area(const ThroatSection& s);

// r_eq = √(A_f/π): radius of the disc with the void area (YADE computeEquivalentRadius).
double equivalent_radius(double void_area);

// r_ins: circle tangent to the section's solids, |x − c_i| = r_i + r and n·x − d = r; differences
// of the circle equations and the line equations are linear, x = u + v r, and the first circle
// gives a r² + b r + c = 0, smallest positive root (YADE computeEffectiveRadiusByPosRadius). NaN if
// none.
double inscribed_radius(const ThroatSection& s);

// ΔF(r) = L_NW + L_NS − A_NW / r: MS-P force balance (θ = 0, P_c = γ/r) of a section whose corners
// hold pendular menisci of radius r (model-brief §1.4; Lindquist 2006). Zero at the entry radius.
double msp_force_balance(const ThroatSection& s, double r);

// r_MSP: root of ΔF(r) = 0 in [r_min, r_ins], r_min = max(half gaps between neighbouring solids,
// 1e-9 r_ins), with YADE's rules when ΔF has no sign change (r_ins if ΔF(r_ins) < 0 or ΔF(r_min) >
// ΔF(r_ins), r_min if ΔF(r_min) > 0); solved to 1e-13 r_ins (YADE computeMSPRcByPosRadius).
double msp_radius(const ThroatSection& s, double r_ins);

// P_e = γ / r_MSP: MS-P entry pressure (one in-plane curvature; YADE nPcThroat,
// entryMethodCorrection 1).
double entry_pressure_msp(double surface_tension, double r_msp);

// P_e = 2 γ cos θ / r_ins: Young–Laplace entry pressure of the inscribed circle (Washburn).
double entry_pressure_inscribed(double surface_tension, double contact_angle_rad, double r_ins);

} // namespace dempnm::pnm
