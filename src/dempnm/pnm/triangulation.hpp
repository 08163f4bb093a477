#pragma once
// The regular (weighted Delaunay) triangulation of spheres, weights r² (model-brief §1.1). This is
// the only interface to CGAL: triangulation.cpp is the one translation unit that includes it
// (Regular_triangulation_3 with Exact_predicates_inexact_constructions_kernel, vertex info = the
// sphere's index, bulk insertion by the range constructor).
#include "dempnm/core/types.hpp"

#include <array>
#include <span>
#include <vector>

namespace dempnm::pnm {

/// The combinatorics of the triangulation; all geometry is computed from the input coordinates.
struct Triangulation {
    /// Finite cells, positively oriented; a vertex id is a sphere index (≥ 0) or −1 − k for the
    /// k-th extra (wall) sphere.
    std::vector<std::array<Index, 4>> cells;
    /// neighbours[c][j]: the cell across the facet opposite vertex j, or −1 if that is an infinite
    /// cell (the facet is on the convex hull).
    std::vector<std::array<Index, 4>> neighbours;
    /// Spheres whose power cell is empty, so that they are not vertices (hidden by neighbours).
    std::vector<Index> hidden_spheres;
    /// For each hidden sphere, the finite cell containing its centre, or −1.
    std::vector<Index> hidden_sphere_cells;
};

/// Triangulate the spheres (centres, radii) and `extra` spheres (e.g. the huge spheres standing for
/// walls). Throws InputError if the spheres span fewer than three dimensions. Radii must be > 0.
Triangulation regular_triangulation(std::span<const Vec3> centres, std::span<const double> radii,
                                    std::span<const Vec3> extra_centres,
                                    std::span<const double> extra_radii);

/// Affine dimension of a point set, with exact predicates: −1 (empty), 0 (one point), 1
/// (collinear), 2 (coplanar) or 3.
int affine_dimension(std::span<const Vec3> points);

} // namespace dempnm::pnm
