#include "dempnm/pnm/network.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/core/timer.hpp"
#include "dempnm/pnm/triangulation.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>

namespace dempnm::pnm {
namespace {

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string fmt(const Vec3& v) {
    return "(" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + ")";
}

int other_axis(int axis, int k) {
    return (axis + 1 + k) % 3;
}

void validate(std::span<const Vec3> centres, std::span<const double> radii, const Specimen& s,
              const NetworkOptions& o) {
    if (centres.size() != radii.size())
        throw InputError("pore network: " + std::to_string(centres.size()) + " centres but " +
                         std::to_string(radii.size()) + " radii");
    if (centres.size() < 4)
        throw InputError("pore network: " + std::to_string(centres.size()) +
                         " sphere(s) given, a pore network needs at least 4");
    for (std::size_t i = 0; i < radii.size(); ++i) {
        if (!(std::isfinite(radii[i]) && radii[i] > 0.0))
            throw InputError("pore network: sphere " + std::to_string(i) + " has radius " +
                             fmt(radii[i]) + ", expected a finite radius > 0");
        if (!centres[i].allFinite())
            throw InputError("pore network: sphere " + std::to_string(i) +
                             " has a non-finite centre");
    }
    if (s.axis < 0 || s.axis > 2)
        throw InputError("pore network: axis " + std::to_string(s.axis) + ", expected 0, 1 or 2");
    if (s.shape == SpecimenShape::box) {
        if (!(s.box_min.allFinite() && s.box_max.allFinite() &&
              (s.box_max - s.box_min).minCoeff() > 0.0))
            throw InputError("pore network: box " + fmt(s.box_min) + " – " + fmt(s.box_max) +
                             " is empty, expected min < max on every axis");
    } else if (!(s.radius > 0.0 && std::isfinite(s.radius) && s.axial_max > s.axial_min &&
                 std::isfinite(s.centre[0]) && std::isfinite(s.centre[1])))
        throw InputError("pore network: cylinder radius " + fmt(s.radius) + ", axial range [" +
                         fmt(s.axial_min) + ", " + fmt(s.axial_max) +
                         "], expected radius > 0 and min < max");
    if (!(o.surface_tension > 0.0 && std::isfinite(o.surface_tension)))
        throw InputError("pore network: surface tension " + fmt(o.surface_tension) +
                         " N/m, expected > 0");
    if (!(o.contact_angle >= 0.0 && o.contact_angle < 0.5 * pi))
        throw InputError("pore network: contact angle " + fmt(o.contact_angle * 180.0 / pi) +
                         " deg, expected in [0, 90) deg");
    if (o.entry_pressure == EntryPressureMethod::msp && o.contact_angle != 0.0)
        throw InputError("pore network: the MS-P entry pressure is implemented for a contact "
                         "angle of 0 only (got " +
                         fmt(o.contact_angle * 180.0 / pi) +
                         " deg); use the inscribed-circle method for θ > 0");
    if (!(o.lateral_alpha > 0.0) || !(o.far_factor >= 10.0))
        throw InputError("pore network: lateral_alpha must be > 0 and far_factor >= 10");
    for (std::size_t i = 0; i < centres.size(); ++i) {
        const Vec3& c = centres[i];
        bool inside = true;
        if (s.shape == SpecimenShape::box) {
            inside = (c - s.box_min).minCoeff() >= 0.0 && (s.box_max - c).minCoeff() >= 0.0;
        } else {
            inside = s.radial_distance(c) <= s.radius && c[s.axis] >= s.axial_min &&
                     c[s.axis] <= s.axial_max;
        }
        if (!inside)
            throw InputError("pore network: sphere " + std::to_string(i) + " has its centre " +
                             fmt(c) + " outside the specimen (" +
                             (s.shape == SpecimenShape::box
                                  ? "box " + fmt(s.box_min) + " – " + fmt(s.box_max)
                                  : "cylinder radius " + fmt(s.radius) + ", axial [" +
                                        fmt(s.axial_min) + ", " + fmt(s.axial_max) + "]") +
                             ")");
    }
}

} // namespace

std::uint8_t side_faces(int axis) {
    const unsigned tb = (1u << bottom_wall(axis)) | (1u << top_wall(axis));
    return static_cast<std::uint8_t>((0x3Fu & ~tb) | face_lateral);
}

std::string face_name(int bit) {
    static const char* names[] = {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max", "lateral"};
    return bit >= 0 && bit < 7 ? names[bit] : "?";
}

double Specimen::volume() const {
    if (shape == SpecimenShape::box)
        return (box_max - box_min).prod();
    return pi * radius * radius * (axial_max - axial_min);
}

std::uint8_t Specimen::wall_mask() const {
    if (shape == SpecimenShape::box)
        return 0x3F;
    return static_cast<std::uint8_t>((1u << bottom_wall(axis)) | (1u << top_wall(axis)));
}

WallPlane Specimen::wall(int w) const {
    const int a = w / 2;
    const bool is_min = w % 2 == 0;
    double lo = 0.0, hi = 0.0;
    if (shape == SpecimenShape::box) {
        lo = box_min[a];
        hi = box_max[a];
    } else {
        lo = axial_min;
        hi = axial_max;
    }
    WallPlane p;
    p.normal = Vec3::Unit(a) * (is_min ? 1.0 : -1.0);
    p.offset = is_min ? lo : -hi;
    return p;
}

double Specimen::radial_distance(const Vec3& x) const {
    const double u = x[other_axis(axis, 0)] - centre[0];
    const double v = x[other_axis(axis, 1)] - centre[1];
    return std::sqrt(u * u + v * v);
}

double Specimen::size() const {
    if (shape == SpecimenShape::box)
        return (box_max - box_min).maxCoeff();
    return std::max(2.0 * radius, axial_max - axial_min);
}

bool Specimen::cylinder_holds(const Vec3& x, double tolerance_fraction) const {
    const double tol = tolerance_fraction * size();
    return radial_distance(x) <= radius + tol && x[axis] >= axial_min - tol &&
           x[axis] <= axial_max + tol;
}

std::size_t PoreNetwork::boundary_pore_count() const {
    return static_cast<std::size_t>(
        std::count_if(pore_boundary.begin(), pore_boundary.end(), [](auto b) { return b != 0; }));
}

double PoreNetwork::porosity(bool interior_only) const {
    double v = 0.0, t = 0.0;
    for (std::size_t p = 0; p < pore_count(); ++p) {
        if (interior_only && pore_boundary[p])
            continue;
        v += pore_volume[p];
        t += pore_region_volume[p];
    }
    return t > 0.0 ? v / t : 0.0;
}

Specimen bounding_box(std::span<const Vec3> centres, std::span<const double> radii, int axis) {
    Specimen s;
    s.shape = SpecimenShape::box;
    s.axis = axis;
    s.box_min = Vec3::Constant(std::numeric_limits<double>::infinity());
    s.box_max = -s.box_min;
    for (std::size_t i = 0; i < centres.size() && i < radii.size(); ++i) {
        s.box_min = s.box_min.cwiseMin(centres[i] - Vec3::Constant(radii[i]));
        s.box_max = s.box_max.cwiseMax(centres[i] + Vec3::Constant(radii[i]));
    }
    return s;
}

double throat_entry_pressure(const NetworkOptions& o, double r_msp, double r_ins) {
    return o.entry_pressure == EntryPressureMethod::msp
               ? entry_pressure_msp(o.surface_tension, r_msp)
               : entry_pressure_inscribed(o.surface_tension, o.contact_angle, r_ins);
}

namespace {

/// Drop the cells of a cylinder's lateral surface, from the hull inwards (module comment):
/// `dropped` holds the cells already outside and receives the peeled ones.
template <class RegionOf>
void peel_lateral_cells(const Triangulation& tri, std::span<const double> radii,
                        const Specimen& specimen, const NetworkOptions& options,
                        const RegionOf& region_of, std::vector<std::uint8_t>& dropped) {
    const std::size_t ncell = tri.cells.size();
    const double r_max = *std::max_element(radii.begin(), radii.end());
    const double alpha2 = std::pow(options.lateral_alpha * r_max, 2);
    std::vector<std::uint8_t> tested(ncell, 0);
    std::deque<Index> queue;
    for (std::size_t c = 0; c < ncell; ++c) {
        bool outer = false;
        for (Index n : tri.neighbours[c])
            outer = outer || n < 0 || dropped[n];
        if (outer && !dropped[c])
            queue.push_back(static_cast<Index>(c));
    }
    while (!queue.empty()) {
        const Index c = queue.front();
        queue.pop_front();
        if (dropped[c] || tested[c])
            continue;
        tested[c] = 1;
        Vec3 o;
        double rho2 = 0.0;
        const bool ok = orthocentre(region_of(tri.cells[c]), o, rho2);
        // A platen cell's orthocentre lies on the platen (its power equals the wall's only
        // there): up to rounding, hence the tolerance relative to the specimen's size.
        const bool outside =
            !ok || !o.allFinite() || rho2 > alpha2 || !specimen.cylinder_holds(o);
        if (!outside)
            continue;
        dropped[c] = 1;
        for (Index n : tri.neighbours[c])
            if (n >= 0 && !dropped[n])
                queue.push_back(n);
    }
}

/// The triangulation of a specimen with its walls as vertices (ids −1 − w) and the cells
/// outside it marked: spanning two opposite walls, made of walls only, or (cylinder) peeled.
struct SpecimenCells {
    Triangulation tri;
    std::array<WallPlane, wall_count> walls{};
    std::vector<std::uint8_t> dropped;
};

std::array<RegionVertex, 4> cell_region(const std::array<Index, 4>& c,
                                        const std::array<WallPlane, wall_count>& walls,
                                        std::span<const Vec3> centres,
                                        std::span<const double> radii) {
    std::array<RegionVertex, 4> r{};
    for (int i = 0; i < 4; ++i) {
        if (is_wall_vertex(c[i])) {
            r[i].is_wall = true;
            r[i].wall = walls[wall_of_vertex(c[i])];
        } else {
            r[i].centre = centres[c[i]];
            r[i].radius = radii[c[i]];
        }
    }
    return r;
}

SpecimenCells specimen_cells(std::span<const Vec3> centres, std::span<const double> radii,
                             const Specimen& specimen, const NetworkOptions& options) {
    SpecimenCells out;
    // Walls as huge spheres whose surface touches the wall plane (YADE addBoundingPlane).
    const std::uint8_t mask = specimen.wall_mask();
    auto& walls = out.walls;
    std::vector<Vec3> far_centres;
    std::vector<double> far_radii;
    std::vector<int> far_wall;
    const double size = specimen.size();
    Vec3 middle = Vec3::Zero();
    if (specimen.shape == SpecimenShape::box) {
        middle = 0.5 * (specimen.box_min + specimen.box_max);
    } else {
        middle[other_axis(specimen.axis, 0)] = specimen.centre[0];
        middle[other_axis(specimen.axis, 1)] = specimen.centre[1];
        middle[specimen.axis] = 0.5 * (specimen.axial_min + specimen.axial_max);
    }
    const double far_radius = options.far_factor * size;
    for (int w = 0; w < wall_count; ++w) {
        if (!(mask & (1u << w)))
            continue;
        walls[w] = specimen.wall(w);
        const Vec3 on_wall = walls[w].project(middle);
        far_centres.push_back(on_wall - far_radius * walls[w].normal);
        far_radii.push_back(far_radius);
        far_wall.push_back(w);
    }
    out.tri = regular_triangulation(centres, radii, far_centres, far_radii);
    auto& tri = out.tri;
    const std::size_t ncell = tri.cells.size();
    // Vertex ids: extra sphere k → wall far_wall[k].
    for (auto& c : tri.cells)
        for (auto& v : c)
            if (v < 0)
                v = -1 - far_wall[wall_of_vertex(v)];
    // Cells outside the specimen: spanning two opposite walls or made of walls only.
    out.dropped.assign(ncell, 0);
    for (std::size_t c = 0; c < ncell; ++c) {
        unsigned m = 0;
        for (Index v : tri.cells[c])
            if (is_wall_vertex(v))
                m |= 1u << wall_of_vertex(v);
        bool spans = std::popcount(m) >= 4;
        for (int a = 0; a < 3; ++a)
            spans = spans || ((m >> (2 * a)) & 3u) == 3u;
        out.dropped[c] = spans ? 1 : 0;
    }
    // Cylinder: peel from the hull inwards (module comment).
    if (specimen.shape == SpecimenShape::cylinder)
        peel_lateral_cells(
            tri, radii, specimen, options,
            [&](const std::array<Index, 4>& c) { return cell_region(c, walls, centres, radii); },
            out.dropped);
    return out;
}

} // namespace

std::vector<std::array<Index, 3>> lateral_surface(std::span<const Vec3> centres,
                                                  std::span<const double> radii,
                                                  const Specimen& specimen,
                                                  const NetworkOptions& options) {
    validate(centres, radii, specimen, options);
    if (specimen.shape != SpecimenShape::cylinder)
        throw InputError("pore network: the lateral surface is defined for a cylindrical "
                         "specimen only");
    const SpecimenCells cells = specimen_cells(centres, radii, specimen, options);
    std::vector<std::array<Index, 3>> facets;
    for (std::size_t c = 0; c < cells.tri.cells.size(); ++c) {
        if (cells.dropped[c])
            continue;
        const auto& v = cells.tri.cells[c];
        for (int j = 0; j < 4; ++j) {
            const Index n = cells.tri.neighbours[c][j];
            if (n >= 0 && !cells.dropped[n])
                continue;
            // A positively oriented cell (v0, v1, v2, v3): the facet (j+1, j+2, j+3) opposite
            // vertex j faces away from it for even j, towards it for odd j.
            std::array<Index, 3> f{v[(j + 1) % 4], v[(j + 2) % 4], v[(j + 3) % 4]};
            if (j % 2 == 1)
                std::swap(f[1], f[2]);
            int nwall = 0;
            for (Index x : f)
                nwall += is_wall_vertex(x) ? 1 : 0;
            if (nwall <= 1)
                facets.push_back(f);
        }
    }
    return facets;
}

PoreNetwork build_pore_network(std::span<const Vec3> centres, std::span<const double> radii,
                               const Specimen& specimen, const NetworkOptions& options) {
    validate(centres, radii, specimen, options);
    PoreNetwork net;
    net.specimen = specimen;
    net.sphere_count = centres.size();
    const Timer timer;

    const std::uint8_t mask = specimen.wall_mask();
    SpecimenCells cells = specimen_cells(centres, radii, specimen, options);
    const Triangulation& tri = cells.tri;
    const auto& walls = cells.walls;
    const std::vector<std::uint8_t>& dropped = cells.dropped;
    net.stats.triangulation_seconds = timer.seconds();
    const Timer geometry_timer;
    const std::size_t ncell = tri.cells.size();
    net.stats.finite_cells = ncell;
    const auto region_of = [&](const std::array<Index, 4>& c) {
        return cell_region(c, walls, centres, radii);
    };

    std::vector<Index> pore_of_cell(ncell, -1);
    std::vector<Index> cell_of_pore;
    for (std::size_t c = 0; c < ncell; ++c) {
        if (dropped[c]) {
            ++net.stats.dropped_cells;
            continue;
        }
        pore_of_cell[c] = static_cast<Index>(cell_of_pore.size());
        cell_of_pore.push_back(static_cast<Index>(c));
    }
    const std::size_t npore = cell_of_pore.size();
    net.pore_vertices.resize(npore);
    net.pore_volume.resize(npore);
    net.pore_region_volume.resize(npore);
    net.pore_inscribed_radius.resize(npore);
    net.pore_centre.resize(npore);
    net.pore_boundary.assign(npore, 0);
    net.pore_throats.assign(npore, {-1, -1, -1, -1});

    std::vector<double> raw_volume(npore);
#pragma omp parallel for schedule(static)
    for (std::size_t p = 0; p < npore; ++p) {
        const auto& c = tri.cells[cell_of_pore[p]];
        net.pore_vertices[p] = c;
        const auto region = region_of(c);
        const double v_region = region_volume(region);
        double v_solid = 0.0;
        Vec3 mean = Vec3::Zero();
        int nsphere = 0;
        for (int i = 0; i < 4; ++i) {
            if (region[i].is_wall)
                continue;
            v_solid += spherical_sector_volume(region_solid_angle(region, i), region[i].radius);
            mean += region[i].centre;
            ++nsphere;
        }
        mean /= nsphere;
        Vec3 centre = mean;
        unsigned bits = 0;
        for (int i = 0; i < 4; ++i) {
            if (!region[i].is_wall)
                continue;
            centre -= 0.5 * region[i].wall.distance(mean) * region[i].wall.normal;
            bits |= 1u << wall_of_vertex(c[i]);
        }
        net.pore_region_volume[p] = v_region;
        raw_volume[p] = v_region - v_solid;
        const double rb = pore_body_radius(region);
        net.pore_inscribed_radius[p] = rb > 0.0 ? rb : 0.0;
        net.pore_centre[p] = centre;
        bool outer = false;
        for (Index n : tri.neighbours[cell_of_pore[p]])
            outer = outer || n < 0 || dropped[n];
        if (outer && (specimen.shape == SpecimenShape::cylinder || bits == 0))
            bits |= face_lateral;
        net.pore_boundary[p] = static_cast<std::uint8_t>(bits);
    }

    // Hidden spheres: solid inside the pore that contains their centre (model-brief D15).
    net.sphere_hidden.assign(centres.size(), 0);
    net.hidden_sphere_count = tri.hidden_spheres.size();
    for (std::size_t k = 0; k < tri.hidden_spheres.size(); ++k) {
        const Index s = tri.hidden_spheres[k];
        net.sphere_hidden[s] = 1;
        const Index c = tri.hidden_sphere_cells[k];
        if (c >= 0 && pore_of_cell[c] >= 0)
            raw_volume[pore_of_cell[c]] -= 4.0 / 3.0 * pi * std::pow(radii[s], 3);
    }
    for (std::size_t p = 0; p < npore; ++p) {
        if (raw_volume[p] < 0.0) {
            ++net.stats.clamped_pores;
            net.stats.clamped_volume -= raw_volume[p];
        }
        net.pore_volume[p] = std::max(0.0, raw_volume[p]);
    }
    for (std::size_t i = 0; i < centres.size(); ++i) {
        net.solid_volume += 4.0 / 3.0 * pi * std::pow(radii[i], 3);
        bool protrudes = false;
        for (int w = 0; w < wall_count; ++w)
            if (mask & (1u << w))
                protrudes = protrudes || walls[w].distance(centres[i]) < radii[i] * (1.0 - 1e-9);
        if (protrudes)
            ++net.stats.protruding_spheres;
    }

    // Throats: one per facet shared by two pores, numbered in pore order.
    for (std::size_t p = 0; p < npore; ++p) {
        const Index cell = cell_of_pore[p];
        for (int j = 0; j < 4; ++j) {
            const Index nc = tri.neighbours[cell][j];
            if (nc < 0 || pore_of_cell[nc] < 0 || pore_of_cell[nc] < static_cast<Index>(p))
                continue;
            const Index q = pore_of_cell[nc];
            const Index t = static_cast<Index>(net.throat_pores.size());
            const auto& c = tri.cells[cell];
            net.throat_pores.push_back({static_cast<Index>(p), q});
            net.throat_vertices.push_back({c[(j + 1) % 4], c[(j + 2) % 4], c[(j + 3) % 4]});
            net.pore_throats[p][j] = t;
            for (int k = 0; k < 4; ++k)
                if (tri.neighbours[nc][k] == cell)
                    net.pore_throats[q][k] = t;
        }
    }
    const std::size_t nthroat = net.throat_pores.size();
    net.throat_area.resize(nthroat);
    net.throat_void_area.resize(nthroat);
    net.throat_inscribed_radius.resize(nthroat);
    net.throat_equivalent_radius.resize(nthroat);
    net.throat_msp_radius.resize(nthroat);
    net.throat_entry_pressure.resize(nthroat);
    std::vector<std::uint8_t> closed(nthroat, 0);
#pragma omp parallel for schedule(dynamic, 256)
    for (std::size_t t = 0; t < nthroat; ++t) {
        const auto& v = net.throat_vertices[t];
        std::array<Index, 3> sph{};
        std::array<int, 3> wl{};
        int ns = 0, nw = 0;
        for (Index x : v) {
            if (is_wall_vertex(x))
                wl[nw++] = wall_of_vertex(x);
            else
                sph[ns++] = x;
        }
        ThroatSection s;
        bool ok = true;
        if (nw == 0)
            s = throat_section(centres[sph[0]], centres[sph[1]], centres[sph[2]], radii[sph[0]],
                               radii[sph[1]], radii[sph[2]]);
        else if (nw == 1)
            s = throat_section(centres[sph[0]], centres[sph[1]], radii[sph[0]], radii[sph[1]],
                               walls[wl[0]]);
        else if (nw == 2)
            s = throat_section(centres[sph[0]], radii[sph[0]], walls[wl[0]], walls[wl[1]]);
        else
            ok = false;
        double r_ins = ok ? inscribed_radius(s) : 0.0;
        if (!(r_ins > 0.0)) {
            r_ins = 0.0;
            closed[t] = 1;
        }
        const double a_void = ok ? std::max(0.0, throat_void_area(s)) : 0.0;
        const double r_msp = r_ins > 0.0 ? msp_radius(s, r_ins) : 0.0;
        net.throat_area[t] = ok ? s.area : 0.0;
        net.throat_void_area[t] = a_void;
        net.throat_inscribed_radius[t] = r_ins;
        net.throat_equivalent_radius[t] = equivalent_radius(a_void);
        net.throat_msp_radius[t] = r_msp;
        net.throat_entry_pressure[t] = throat_entry_pressure(options, r_msp, r_ins);
    }
    net.stats.closed_throats =
        static_cast<std::size_t>(std::count(closed.begin(), closed.end(), 1));

    // Particle ↔ throat and particle ↔ pore maps (CSR, in throat/pore order).
    const auto build_csr = [&](const auto& items, std::vector<Index>& offsets,
                               std::vector<Index>& list) {
        offsets.assign(centres.size() + 1, 0);
        for (const auto& it : items)
            for (Index x : it)
                if (!is_wall_vertex(x))
                    ++offsets[x + 1];
        for (std::size_t i = 0; i < centres.size(); ++i)
            offsets[i + 1] += offsets[i];
        list.resize(offsets.back());
        std::vector<Index> fill(offsets.begin(), offsets.end() - 1);
        for (std::size_t k = 0; k < items.size(); ++k)
            for (Index x : items[k])
                if (!is_wall_vertex(x))
                    list[fill[x]++] = static_cast<Index>(k);
    };
    build_csr(net.throat_vertices, net.particle_throat_offsets, net.particle_throats);
    build_csr(net.pore_vertices, net.particle_pore_offsets, net.particle_pores);

    net.stats.geometry_seconds = geometry_timer.seconds();
    return net;
}

} // namespace dempnm::pnm
