// The only translation unit that includes CGAL (it costs ~15 s and ~850 MB to compile).
#include "dempnm/pnm/triangulation.hpp"

#include "dempnm/core/error.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <string>
#include <utility>

namespace dempnm::pnm {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase =
    CGAL::Triangulation_vertex_base_with_info_3<Index, Kernel,
                                                CGAL::Regular_triangulation_vertex_base_3<Kernel>>;
// Hidden points are found from the vertices' info, so the cells need not keep them (faster).
using CellBase = CGAL::Triangulation_cell_base_with_info_3<
    Index, Kernel,
    CGAL::Regular_triangulation_cell_base_3<Kernel, CGAL::Triangulation_cell_base_3<Kernel>,
                                            CGAL::Discard_hidden_points>>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using Regular = CGAL::Regular_triangulation_3<Kernel, Tds>;
using Point = Kernel::Point_3;
using WeightedPoint = Kernel::Weighted_point_3;

Point to_point(const Vec3& p) {
    return Point(p.x(), p.y(), p.z());
}

} // namespace

int affine_dimension(std::span<const Vec3> points) {
    if (points.empty())
        return -1;
    const Point p0 = to_point(points[0]);
    std::size_t i1 = 0;
    while (i1 < points.size() && to_point(points[i1]) == p0)
        ++i1;
    if (i1 == points.size())
        return 0;
    const Point p1 = to_point(points[i1]);
    std::size_t i2 = i1 + 1;
    while (i2 < points.size() && CGAL::collinear(p0, p1, to_point(points[i2])))
        ++i2;
    if (i2 >= points.size())
        return 1;
    const Point p2 = to_point(points[i2]);
    for (std::size_t i3 = i2 + 1; i3 < points.size(); ++i3)
        if (CGAL::orientation(p0, p1, p2, to_point(points[i3])) != CGAL::COPLANAR)
            return 3;
    return 2;
}

Triangulation regular_triangulation(std::span<const Vec3> centres, std::span<const double> radii,
                                    std::span<const Vec3> extra_centres,
                                    std::span<const double> extra_radii) {
    const int dim = affine_dimension(centres);
    if (dim < 3) {
        const char* what[] = {"no spheres", "all sphere centres coincide",
                              "all sphere centres are collinear",
                              "all sphere centres are coplanar"};
        throw InputError(std::string("pore network: ") + what[dim + 1] +
                         "; a regular triangulation needs spheres spanning three dimensions");
    }
    std::vector<std::pair<WeightedPoint, Index>> points;
    points.reserve(centres.size() + extra_centres.size());
    for (std::size_t i = 0; i < centres.size(); ++i)
        points.emplace_back(WeightedPoint(to_point(centres[i]), radii[i] * radii[i]),
                            static_cast<Index>(i));
    for (std::size_t k = 0; k < extra_centres.size(); ++k)
        points.emplace_back(
            WeightedPoint(to_point(extra_centres[k]), extra_radii[k] * extra_radii[k]),
            static_cast<Index>(-1 - static_cast<Index>(k)));

    const Regular rt(points.begin(), points.end()); // bulk insertion: spatial sort, fast
    if (rt.dimension() < 3)
        throw InputError("pore network: the regular triangulation has dimension " +
                         std::to_string(rt.dimension()) + " < 3");

    Triangulation out;
    out.cells.reserve(rt.number_of_finite_cells());
    Index n = 0;
    for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c) {
        c->info() = n++;
        out.cells.push_back({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(),
                             c->vertex(3)->info()});
    }
    for (auto c = rt.all_cells_begin(); c != rt.all_cells_end(); ++c)
        if (rt.is_infinite(c))
            c->info() = -1;
    out.neighbours.resize(out.cells.size());
    for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c)
        for (int j = 0; j < 4; ++j)
            out.neighbours[c->info()][j] = c->neighbor(j)->info();

    std::vector<char> present(centres.size(), 0);
    for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v)
        if (v->info() >= 0)
            present[v->info()] = 1;
    Regular::Cell_handle hint;
    for (std::size_t i = 0; i < centres.size(); ++i) {
        if (present[i])
            continue;
        out.hidden_spheres.push_back(static_cast<Index>(i));
        hint = hint == Regular::Cell_handle() ? rt.locate(points[i].first)
                                              : rt.locate(points[i].first, hint);
        out.hidden_sphere_cells.push_back(rt.is_infinite(hint) ? -1 : hint->info());
    }
    return out;
}

} // namespace dempnm::pnm
