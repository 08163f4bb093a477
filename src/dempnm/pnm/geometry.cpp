#include "dempnm/pnm/geometry.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace dempnm::pnm {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

double clamped_acos(double x) {
    return std::acos(std::clamp(x, -1.0, 1.0));
}

double angle_between(const Vec2& a, const Vec2& b) {
    const double na = a.norm(), nb = b.norm();
    if (na <= 0.0 || nb <= 0.0)
        return 0.0;
    return clamped_acos(a.dot(b) / (na * nb));
}

// Edge vector from sphere vertex i of a region to its vertex j: towards the sphere centre, or
// along −n towards a wall (the direction of the wall's far-away fictitious sphere).
Vec3 edge_vector(const std::array<RegionVertex, 4>& cell, int i, int j) {
    return cell[j].is_wall ? Vec3(-cell[j].wall.normal) : Vec3(cell[j].centre - cell[i].centre);
}

int first_sphere(const std::array<RegionVertex, 4>& cell) {
    for (int i = 0; i < 4; ++i)
        if (!cell[i].is_wall)
            return i;
    return -1;
}

// Solve M x = rhs for a 3×3 system; false if (relatively) singular.
bool solve3(const Eigen::Matrix3d& m, const Vec3& rhs0, const Vec3& rhs1, Vec3& x0, Vec3& x1) {
    const double det = m.determinant();
    const double scale = m.row(0).norm() * m.row(1).norm() * m.row(2).norm();
    if (!(std::abs(det) > 1e-12 * scale))
        return false;
    const Eigen::Matrix3d inv = m.inverse();
    x0 = inv * rhs0;
    x1 = inv * rhs1;
    return true;
}

// Linear part of the tangency system of a cell: rows for the spheres other than the first one
// (differences of |x − p|² = (r + R)², local coordinates about the first centre) and for the walls
// (n·x = d + R). x = u + v R solves them; `tangent` = false gives the orthocentre system (R = 0
// and equal power instead of tangency, weights r²).
bool cell_linear_system(const std::array<RegionVertex, 4>& cell, int i0, bool tangent, Vec3& u,
                        Vec3& v) {
    Eigen::Matrix3d m;
    Vec3 b0, b1;
    const Vec3& p0 = cell[i0].centre;
    const double r0 = cell[i0].radius;
    int row = 0;
    for (int k = 0; k < 4; ++k) {
        if (k == i0)
            continue;
        if (cell[k].is_wall) {
            const WallPlane& w = cell[k].wall;
            m.row(row) = w.normal.transpose();
            b0[row] = -w.distance(p0);
            b1[row] = tangent ? 1.0 : 0.0;
        } else {
            const Vec3 q = cell[k].centre - p0;
            const double rk = cell[k].radius;
            m.row(row) = 2.0 * q.transpose();
            b0[row] = q.squaredNorm() - (rk * rk - r0 * r0);
            b1[row] = tangent ? -2.0 * (rk - r0) : 0.0;
        }
        ++row;
    }
    return solve3(m, b0, b1, u, v);
}

enum class PairKind { circles, circle_line, line_circle, lines };

struct Pair {
    PairKind kind;
    double distance; // circles: centre distance; circle–line: centre height; lines: corner angle
};

Pair corner_pair(const ThroatSection& s, int i, int j) {
    const auto& a = s.solids[i];
    const auto& b = s.solids[j];
    if (!a.is_line && !b.is_line)
        return {PairKind::circles, (a.centre - b.centre).norm()};
    if (!a.is_line)
        return {PairKind::circle_line, b.normal.dot(a.centre) - b.offset};
    if (!b.is_line)
        return {PairKind::line_circle, a.normal.dot(b.centre) - a.offset};
    return {PairKind::lines, pi - angle_between(a.normal, b.normal)};
}

// Interior angle of the polygon at circle i: between the directions to its two neighbouring
// solids (to a circle: its centre; to a line: the foot of the perpendicular, −n).
double corner_angle(const ThroatSection& s, int i) {
    const auto dir = [&](int j) -> Vec2 {
        const auto& o = s.solids[j];
        return o.is_line ? Vec2(-o.normal) : Vec2(o.centre - s.solids[i].centre);
    };
    return angle_between(dir((i + 2) % 3), dir((i + 1) % 3));
}

void finish_section(ThroatSection& s) {
    for (int i = 0; i < 3; ++i)
        if (!s.solids[i].is_line)
            s.solids[i].corner_angle = corner_angle(s, i);
}

} // namespace

double tetrahedron_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return (b - a).cross(c - a).dot(d - a) / 6.0;
}

double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    return 2.0 * std::atan2(num, den);
}

double spherical_sector_volume(double omega, double radius) {
    return omega * radius * radius * radius / 3.0;
}

double tetrahedron_pore_volume(const std::array<Vec3, 4>& p, const std::array<double, 4>& r) {
    const double v = tetrahedron_volume(p[0], p[1], p[2], p[3]);
    const double orientation = v < 0.0 ? -1.0 : 1.0;
    double solid = 0.0;
    for (int i = 0; i < 4; ++i) {
        const Vec3& o = p[i];
        const double sign = (i % 2 == 0) ? 1.0 : -1.0;
        const double omega =
            sign * orientation *
            solid_angle(p[(i + 1) % 4] - o, p[(i + 2) % 4] - o, p[(i + 3) % 4] - o);
        solid += spherical_sector_volume(omega, r[i]);
    }
    return std::abs(v) - solid;
}

double region_volume(const std::array<RegionVertex, 4>& cell) {
    const int i0 = first_sphere(cell);
    if (i0 < 0)
        return 0.0;
    // Orientation factor D = (−1)^i0 det[rows ≠ i0], rows p − p_i0 (spheres) or −n (walls): the
    // leading coefficient of the cell's orientation determinant as the walls' spheres recede.
    Eigen::Matrix3d m;
    int row = 0;
    std::array<int, 3> walls{};
    std::array<int, 4> spheres{};
    int nw = 0, ns = 1;
    spheres[0] = i0;
    for (int k = 0; k < 4; ++k) {
        if (k == i0)
            continue;
        m.row(row++) = edge_vector(cell, i0, k).transpose();
        if (cell[k].is_wall)
            walls[nw++] = k;
        else
            spheres[ns++] = k;
    }
    const double d = ((i0 % 2 == 0) ? 1.0 : -1.0) * m.determinant();
    const auto h = [&](int sphere, int wall) {
        return cell[wall].wall.distance(cell[sphere].centre);
    };
    switch (nw) {
    case 0:
        return d / 6.0;
    case 1: // truncated prism: projected area × mean height
        return d * (h(spheres[0], walls[0]) + h(spheres[1], walls[0]) + h(spheres[2], walls[0])) /
               6.0;
    case 2: { // cross-section [0, d1(u)] × [0, d2(u)], linear along the edge
        const double a1 = h(spheres[0], walls[0]), a2 = h(spheres[0], walls[1]);
        const double b1 = h(spheres[1], walls[0]), b2 = h(spheres[1], walls[1]);
        return d * (2.0 * a1 * a2 + 2.0 * b1 * b2 + a1 * b2 + a2 * b1) / 6.0;
    }
    default: // box between the centre and the corner
        return d * h(spheres[0], walls[0]) * h(spheres[0], walls[1]) * h(spheres[0], walls[2]);
    }
}

double region_solid_angle(const std::array<RegionVertex, 4>& cell, int i) {
    const double sign = (i % 2 == 0) ? 1.0 : -1.0;
    return sign * solid_angle(edge_vector(cell, i, (i + 1) % 4), edge_vector(cell, i, (i + 2) % 4),
                              edge_vector(cell, i, (i + 3) % 4));
}

double smallest_positive_root(double a, double b, double c) {
    const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
    if (!(scale > 0.0))
        return nan;
    std::array<double, 2> roots{nan, nan};
    if (std::abs(a) <= 1e-14 * scale) {
        if (b != 0.0)
            roots[0] = -c / b;
    } else {
        const double disc = b * b - 4.0 * a * c;
        if (disc < 0.0)
            return nan;
        const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
        roots[0] = q / a;
        if (q != 0.0)
            roots[1] = c / q;
    }
    double best = nan;
    for (double r : roots)
        if (r > 0.0 && !(r >= best))
            best = r;
    return best;
}

double pore_body_radius(const std::array<RegionVertex, 4>& cell) {
    const int i0 = first_sphere(cell);
    if (i0 < 0)
        return nan;
    Vec3 u, v;
    if (!cell_linear_system(cell, i0, true, u, v))
        return nan;
    const double r0 = cell[i0].radius;
    return smallest_positive_root(v.squaredNorm() - 1.0, 2.0 * u.dot(v) - 2.0 * r0,
                                  u.squaredNorm() - r0 * r0);
}

bool orthocentre(const std::array<RegionVertex, 4>& cell, Vec3& centre, double& ortho_radius2) {
    const int i0 = first_sphere(cell);
    if (i0 < 0)
        return false;
    Vec3 u, v;
    if (!cell_linear_system(cell, i0, false, u, v))
        return false;
    centre = cell[i0].centre + u;
    ortho_radius2 = u.squaredNorm() - cell[i0].radius * cell[i0].radius;
    return true;
}

ThroatSection throat_section(const Vec3& a, const Vec3& b, const Vec3& c, double ra, double rb,
                             double rc) {
    ThroatSection s;
    const Vec3 ab = b - a, ac = c - a;
    const double lab = ab.norm();
    const Vec3 e1 = ab / lab;
    const Vec3 perp = ac - ac.dot(e1) * e1;
    const double h = perp.norm();
    s.solids[0].centre = Vec2(0.0, 0.0);
    s.solids[1].centre = Vec2(lab, 0.0);
    s.solids[2].centre = Vec2(ac.dot(e1), h);
    s.solids[0].radius = ra;
    s.solids[1].radius = rb;
    s.solids[2].radius = rc;
    s.area = 0.5 * lab * h;
    finish_section(s);
    return s;
}

ThroatSection throat_section(const Vec3& a, const Vec3& b, double ra, double rb,
                             const WallPlane& wall) {
    ThroatSection s;
    const double ha = wall.distance(a), hb = wall.distance(b);
    const double width = (wall.project(b) - wall.project(a)).norm();
    s.solids[0].centre = Vec2(0.0, ha);
    s.solids[0].radius = ra;
    s.solids[1].centre = Vec2(width, hb);
    s.solids[1].radius = rb;
    s.solids[2].is_line = true;
    s.solids[2].normal = Vec2(0.0, 1.0);
    s.solids[2].offset = 0.0;
    s.solids[2].length = width;
    s.area = 0.5 * width * (ha + hb);
    finish_section(s);
    return s;
}

ThroatSection throat_section(const Vec3& a, double ra, const WallPlane& wall1,
                             const WallPlane& wall2) {
    ThroatSection s;
    const double h1 = wall1.distance(a), h2 = wall2.distance(a);
    // Coordinates (distance from wall 1, distance from wall 2).
    s.solids[0].centre = Vec2(h1, h2);
    s.solids[0].radius = ra;
    s.solids[1].is_line = true;
    s.solids[1].normal = Vec2(1.0, 0.0);
    s.solids[1].length = h2;
    s.solids[2].is_line = true;
    s.solids[2].normal = Vec2(0.0, 1.0);
    s.solids[2].length = h1;
    s.area = h1 * h2;
    finish_section(s);
    return s;
}

double throat_void_area(const ThroatSection& s) {
    double solid = 0.0;
    for (const auto& o : s.solids)
        if (!o.is_line)
            solid += 0.5 * o.radius * o.radius * o.corner_angle;
    return s.area - solid;
}

double equivalent_radius(double void_area) {
    return void_area > 0.0 ? std::sqrt(void_area / pi) : 0.0;
}

double inscribed_radius(const ThroatSection& s) {
    int c0 = -1;
    for (int i = 0; i < 3 && c0 < 0; ++i)
        if (!s.solids[i].is_line)
            c0 = i;
    if (c0 < 0)
        return nan;
    const Vec2 p0 = s.solids[c0].centre;
    const double r0 = s.solids[c0].radius;
    Eigen::Matrix2d m;
    Vec2 b0, b1;
    int row = 0;
    for (int k = 0; k < 3; ++k) {
        if (k == c0)
            continue;
        const auto& o = s.solids[k];
        if (o.is_line) {
            m.row(row) = o.normal.transpose();
            b0[row] = o.offset - o.normal.dot(p0);
            b1[row] = 1.0;
        } else {
            const Vec2 q = o.centre - p0;
            m.row(row) = 2.0 * q.transpose();
            b0[row] = q.squaredNorm() - (o.radius * o.radius - r0 * r0);
            b1[row] = -2.0 * (o.radius - r0);
        }
        ++row;
    }
    const double det = m.determinant();
    if (!(std::abs(det) > 1e-12 * m.row(0).norm() * m.row(1).norm()))
        return nan;
    const Eigen::Matrix2d inv = m.inverse();
    const Vec2 u = inv * b0, v = inv * b1;
    return smallest_positive_root(v.squaredNorm() - 1.0, 2.0 * u.dot(v) - 2.0 * r0,
                                  u.squaredNorm() - r0 * r0);
}

namespace {

// G(r) = r ΔF(r) = r (L_NW + L_NS) − A_NW: the MS-P balance without the 1/r singularity (same root,
// smooth as r → 0), and its derivative G'(r) (for Newton steps) when `slope` is given.
double msp_balance_times_r(const ThroatSection& s, double r, double* slope = nullptr) {
    double arc_angle = 0.0, arc_angle_d = 0.0; // Φ = L_NW / r and dΦ/dr
    double wet_area = 0.0, wet_area_d = 0.0;   // S_W (corner menisci) and dS_W/dr
    std::array<double, 3> covered{0, 0, 0};    // circles: angle under menisci; lines: wet length
    std::array<double, 3> covered_d{0, 0, 0};
    const auto safe_inv = [](double x) { return x > 1e-300 ? 1.0 / x : 0.0; };
    for (int k = 0; k < 3; ++k) {
        const int i = k, j = (k + 1) % 3;
        const Pair p = corner_pair(s, i, j);
        switch (p.kind) {
        case PairKind::circles: {
            // Meniscus centre M at r_i + r and r_j + r from the two centres (law of cosines); the
            // angle at M is π − ψ_i − ψ_j, the triangle's area ½ d_i e sin ψ_i.
            const double ri = s.solids[i].radius, rj = s.solids[j].radius, e = p.distance;
            const double di = ri + r, dj = rj + r;
            const double ci = std::clamp((di * di + e * e - dj * dj) / (2.0 * di * e), -1.0, 1.0);
            const double cj = std::clamp((dj * dj + e * e - di * di) / (2.0 * dj * e), -1.0, 1.0);
            const double si = std::sqrt(1.0 - ci * ci), sj = std::sqrt(1.0 - cj * cj);
            const double psi_i = std::acos(ci), psi_j = std::acos(cj);
            const double phi = std::max(0.0, pi - psi_i - psi_j);
            arc_angle += phi;
            wet_area += 0.5 * di * e * si - 0.5 * phi * r * r - 0.5 * psi_i * ri * ri -
                        0.5 * psi_j * rj * rj;
            covered[i] += psi_i;
            covered[j] += psi_j;
            if (slope) {
                const double ci_d = (di - dj) / (di * e) - ci / di;
                const double cj_d = (dj - di) / (dj * e) - cj / dj;
                const double psi_i_d = -ci_d * safe_inv(si), psi_j_d = -cj_d * safe_inv(sj);
                const double phi_d = phi > 0.0 ? -psi_i_d - psi_j_d : 0.0;
                arc_angle_d += phi_d;
                wet_area_d += 0.5 * e * (si + di * ci * psi_i_d) - phi * r - 0.5 * phi_d * r * r -
                              0.5 * psi_i_d * ri * ri - 0.5 * psi_j_d * rj * rj;
                covered_d[i] += psi_i_d;
                covered_d[j] += psi_j_d;
            }
            break;
        }
        case PairKind::circle_line:
        case PairKind::line_circle: {
            // Meniscus centre at height r over the wall and r_c + r from the centre; the corner is
            // the trapezoid (centre, M, foot of M, foot of the centre) minus the two sectors.
            const int c = p.kind == PairKind::circle_line ? i : j;
            const int l = p.kind == PairKind::circle_line ? j : i;
            const double rc = s.solids[c].radius, h = p.distance;
            const double dc = rc + r;
            const double u = std::clamp((h - r) / dc, -1.0, 1.0);
            const double su = std::sqrt(1.0 - u * u);
            const double psi = std::acos(u);
            const double phi = pi - psi;
            const double shift = dc * su;
            arc_angle += phi;
            wet_area += 0.5 * shift * (h + r) - 0.5 * psi * rc * rc - 0.5 * phi * r * r;
            covered[c] += psi;
            covered[l] += shift;
            if (slope) {
                const double psi_d = (rc + h) / (dc * dc) * safe_inv(su);
                const double shift_d = (rc + h) * safe_inv(shift);
                arc_angle_d -= psi_d;
                wet_area_d += 0.5 * shift_d * (h + r) + 0.5 * shift - 0.5 * psi_d * rc * rc -
                              phi * r + 0.5 * psi_d * r * r;
                covered_d[c] += psi_d;
                covered_d[l] += shift_d;
            }
            break;
        }
        case PairKind::lines: {
            // Meniscus in a wall corner of angle β: kite of tangent length r/tan(β/2).
            const double beta = p.distance;
            const double cot = 1.0 / std::tan(0.5 * beta);
            const double phi = pi - beta;
            arc_angle += phi;
            wet_area += r * r * cot - 0.5 * phi * r * r;
            covered[i] += r * cot;
            covered[j] += r * cot;
            if (slope) {
                wet_area_d += 2.0 * r * cot - phi * r;
                covered_d[i] += cot;
                covered_d[j] += cot;
            }
            break;
        }
        }
    }
    double solid_length = 0.0, solid_length_d = 0.0; // L_NS
    for (int i = 0; i < 3; ++i) {
        const auto& o = s.solids[i];
        if (o.is_line) {
            solid_length += o.length - covered[i];
            solid_length_d -= covered_d[i];
        } else {
            solid_length += o.radius * (o.corner_angle - covered[i]);
            solid_length_d -= o.radius * covered_d[i];
        }
    }
    const double nw_area = throat_void_area(s) - wet_area; // A_NW
    if (slope)
        *slope = 2.0 * r * arc_angle + r * r * arc_angle_d + solid_length + r * solid_length_d +
                 wet_area_d;
    return r * (r * arc_angle + solid_length) - nw_area;
}

} // namespace

double msp_force_balance(const ThroatSection& s, double r) {
    return msp_balance_times_r(s, r) / r;
}

double msp_radius(const ThroatSection& s, double r_ins) {
    if (!(r_ins > 0.0))
        return r_ins;
    double r_min = 1e-9 * r_ins;
    for (int k = 0; k < 3; ++k) {
        const int i = k, j = (k + 1) % 3;
        const Pair p = corner_pair(s, i, j);
        double half_gap = 0.0;
        if (p.kind == PairKind::circles)
            half_gap = 0.5 * (p.distance - s.solids[i].radius - s.solids[j].radius);
        else if (p.kind == PairKind::circle_line)
            half_gap = 0.5 * (p.distance - s.solids[i].radius);
        else if (p.kind == PairKind::line_circle)
            half_gap = 0.5 * (p.distance - s.solids[j].radius);
        r_min = std::max(r_min, half_gap);
    }
    const double r_max = r_ins;
    if (r_min >= r_max)
        return r_max;
    const double tol = 1e-13 * r_ins;
    // Fast path: Newton steps on G from r = 0.6 r_ins (the root lies near 0.57–0.7 r_ins,
    // model-brief §1.4). Accepted when they converge inside (r_min, r_max); otherwise the bracketed
    // solve below decides, with YADE's rules.
    {
        double x = 0.6 * r_ins;
        if (!(x > r_min))
            x = 0.5 * (r_min + r_max);
        for (int it = 0; it < 20; ++it) {
            double dg = 0.0;
            const double g = msp_balance_times_r(s, x, &dg);
            if (g == 0.0)
                return x;
            if (!(dg > 0.0))
                break;
            const double next = x - g / dg;
            if (!(next > r_min && next < r_max))
                break;
            if (std::abs(next - x) < tol)
                return next;
            x = next;
        }
    }
    double a = r_min, b = r_max;
    double gb = msp_balance_times_r(s, b);
    if (gb < 0.0)
        return r_max; // YADE: ΔF(r_max) < 0
    // G(r) → −A_void as r → 0: no need to evaluate G at a vanishing r_min (touching spheres).
    double ga = r_min > 1e-6 * r_ins ? msp_balance_times_r(s, a) : -throat_void_area(s);
    // YADE's rules when the bracket holds no sign change (on ΔF = G/r).
    if (ga / a > gb / b)
        return r_max;
    if (ga > 0.0)
        return r_min;
    // Illinois (modified regula falsi) on the smooth G(r) = r ΔF(r): keeps the bracket.
    int side = 0;
    double previous = r_max;
    for (int it = 0; it < 200 && b - a > tol; ++it) {
        double c = (ga * b - gb * a) / (ga - gb);
        if (!(c > a && c < b))
            c = 0.5 * (a + b);
        const double gc = msp_balance_times_r(s, c);
        if (gc == 0.0 || std::abs(c - previous) < tol)
            return c;
        previous = c;
        if (gc > 0.0) {
            b = c;
            gb = gc;
            if (side == 1)
                ga *= 0.5;
            side = 1;
        } else {
            a = c;
            ga = gc;
            if (side == -1)
                gb *= 0.5;
            side = -1;
        }
    }
    return std::abs(ga) < std::abs(gb) ? a : b;
}

double entry_pressure_msp(double surface_tension, double r_msp) {
    return r_msp > 0.0 ? surface_tension / r_msp : std::numeric_limits<double>::infinity();
}

double entry_pressure_inscribed(double surface_tension, double contact_angle_rad, double r_ins) {
    return r_ins > 0.0 ? 2.0 * surface_tension * std::cos(contact_angle_rad) / r_ins
                       : std::numeric_limits<double>::infinity();
}

} // namespace dempnm::pnm
