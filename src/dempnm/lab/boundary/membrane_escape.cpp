// The membrane's escape check (membrane.hpp, "Escape"): which particles lie wholly outside the
// closed surface. The winding number of a point costs one solid angle per facet, so it is asked
// only for the particles that a bound per (angle, height) bin cannot place inside.
#include "dempnm/lab/boundary/membrane.hpp"
#include "dempnm/pnm/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace dempnm::lab {
namespace {

/// Squared distance from the origin to the segment (p, q) of the plane.
double segment_distance2(double px, double py, double qx, double qy) {
    const double ex = qx - px, ey = qy - py;
    const double len2 = ex * ex + ey * ey;
    const double t = len2 > 0.0 ? std::clamp(-(px * ex + py * ey) / len2, 0.0, 1.0) : 0.0;
    const double dx = px + t * ex, dy = py + t * ey;
    return dx * dx + dy * dy;
}

/// Bins of (angle about the axis, height) holding a lower bound of the squared distance from the
/// axis of the lateral surface there.
///
/// Why it is exact for a closed surface around the axis: if a point q strictly between the
/// platens is outside, the horizontal segment from the axis point at q's height (inside) to q
/// leaves the closed surface, so it crosses a facet (not a platen cap: those lie in the platens'
/// planes) at a point of q's angle and height, no farther from the axis than q. That facet spans
/// q's bin, and no point of it is nearer the axis than its projection on the xy plane is. So a
/// point nearer the axis than the least such bound of its bin's facets is inside.
class RadialBound {
  public:
    RadialBound(double cx, double cy, double zlo, double zhi, double layer_height)
        : cx_(cx), cy_(cy), zlo_(zlo), h_(layer_height),
          layers_(1 + static_cast<int>((zhi - zlo) / layer_height)),
          bound2_(static_cast<std::size_t>(sectors * layers_),
                  std::numeric_limits<double>::infinity()) {}

    /// Adds the facet with these corners (3 or 4).
    void add(const Vec3* corner, int n) {
        // Its angular span: the corners' angles unwrapped about the first corner's. A span of π or
        // more (the projection holds or touches the axis) covers every angle at bound 0.
        const double a0 = angle(corner[0]);
        double lo = 0.0, hi = 0.0, zmin = corner[0].z(), zmax = corner[0].z();
        for (int c = 1; c < n; ++c) {
            const double d = std::remainder(angle(corner[c]) - a0, 2.0 * pi);
            lo = std::min(lo, d);
            hi = std::max(hi, d);
            zmin = std::min(zmin, corner[c].z());
            zmax = std::max(zmax, corner[c].z());
        }
        double b2 = 0.0;
        int s_first = 0, s_last = sectors - 1;
        if (hi - lo < pi) {
            // Off the axis, the projection's nearest point to it lies on an edge of its convex
            // hull, and every hull edge joins two corners.
            b2 = std::numeric_limits<double>::infinity();
            for (int c = 0; c < n; ++c)
                for (int d = c + 1; d < n; ++d)
                    b2 = std::min(b2, segment_distance2(corner[c].x() - cx_, corner[c].y() - cy_,
                                                        corner[d].x() - cx_, corner[d].y() - cy_));
            // One sector more on each side for the rounding of the angles.
            s_first = sector(a0 + lo) - 1;
            s_last = sector(a0 + hi) + 1;
        }
        const int l_first = layer(zmin), l_last = layer(zmax);
        for (int l = l_first; l <= l_last; ++l)
            for (int s = s_first; s <= s_last; ++s) {
                double& v = bound2_[index(s, l)];
                v = std::min(v, b2);
            }
    }

    /// Whether the point is certainly inside (see the class comment; q between the platens).
    bool inside(const Vec3& q) const {
        const double dx = q.x() - cx_, dy = q.y() - cy_;
        return dx * dx + dy * dy < bound2_[index(sector(angle(q)), layer(q.z()))];
    }

  private:
    static constexpr int sectors = 256;
    double angle(const Vec3& x) const { return std::atan2(x.y() - cy_, x.x() - cx_); }
    static int sector(double a) { // a in about [−2π, 2π]: any integer, wrapped by index()
        return static_cast<int>(std::floor((a + pi) / (2.0 * pi) * sectors));
    }
    int layer(double z) const {
        return std::clamp(static_cast<int>(std::floor((z - zlo_) / h_)), 0, layers_ - 1);
    }
    std::size_t index(int s, int l) const {
        const int w = ((s % sectors) + sectors) % sectors;
        return static_cast<std::size_t>(l * sectors + w);
    }

    double cx_, cy_, zlo_, h_;
    int layers_;
    std::vector<double> bound2_;
};

} // namespace

double Membrane::winding_number(const Vec3& p) const {
    const auto& ps = s_->particles;
    const auto& axis = s_->cylinders.at(0);
    double omega = 0.0;
    for (const Facet& m : facets_) {
        const Vec3 a = corner(m.corner[0], ps) - p, b = corner(m.corner[1], ps) - p,
                   c = corner(m.corner[2], ps) - p;
        omega += pnm::solid_angle(a, b, c);
        if (m.n == 4) {
            const Vec3 d = corner(m.corner[3], ps) - p;
            omega += pnm::solid_angle(a, c, d);
            // The platen cap, fanned from the axis: the strip's platen edge c → d (P(b) → P(a))
            // is closed by the triangle (d, c, O), O on the axis in the platen's plane.
            const int platen = static_cast<int>((-1 - m.corner[2]) % 2);
            const Vec3 o(axis.cx, axis.cy, s_->planes[platen == 0 ? bottom_ : top_].point.z());
            omega += pnm::solid_angle(d, c, o - p);
        }
    }
    return omega / (4.0 * pi);
}

std::vector<std::int64_t> Membrane::particles_outside() const {
    const auto& ps = s_->particles;
    const auto& axis = s_->cylinders.at(0);
    std::vector<std::int64_t> out;
    if (facets_.empty() || ps.size() == 0)
        return out;
    std::vector<char> on_surface(ps.size(), 0);
    for (const Resolved& r : resolved_)
        for (int c = 0; c < r.n; ++c)
            on_surface[r.particle[c]] = 1;
    const double z_bottom = s_->planes[bottom_].point.z(), z_top = s_->planes[top_].point.z();
    const double z_low = std::min(z_bottom, z_top), z_high = std::max(z_bottom, z_top);
    // The bound holds for a closed surface around the axis (checked at mid-height); an open one
    // (a puncture: open_edges) has every other particle's winding number computed.
    double r_max = 0.0;
    for (double r : ps.radius)
        r_max = std::max(r_max, r);
    const bool bounded = open_edges_ == 0 && z_high > z_low &&
                         winding_number(Vec3(axis.cx, axis.cy, 0.5 * (z_low + z_high))) > 0.5;
    std::optional<RadialBound> bound;
    if (bounded) {
        // Layers of two largest radii (at most 4,096 of them).
        const double layer = std::max(2.0 * r_max, (z_high - z_low) / 4096.0);
        bound.emplace(axis.cx, axis.cy, z_low, z_high, layer);
        for (const Facet& m : facets_) {
            Vec3 corners[4];
            for (int c = 0; c < m.n; ++c)
                corners[c] = corner(m.corner[c], ps);
            bound->add(corners, m.n);
        }
    }
    for (std::size_t k = 0; k < ps.size(); ++k) {
        if (on_surface[k])
            continue;
        // Its innermost point (one radius towards the axis) outside: the whole particle lies
        // beyond the surface through the membrane particles' centres, not a particle that
        // touches that surface or pokes through it between two membrane particles.
        const Vec3& x = ps.position[k];
        const Vec3 towards(axis.cx - x.x(), axis.cy - x.y(), 0.0);
        const double dist = towards.norm();
        const Vec3 inner = dist > ps.radius[k] ? Vec3(x + ps.radius[k] / dist * towards)
                                               : Vec3(axis.cx, axis.cy, x.z());
        if (bound && inner.z() > z_low && inner.z() < z_high && bound->inside(inner))
            continue;
        if (winding_number(inner) < 0.5)
            out.push_back(ps.id[k]);
    }
    std::sort(out.begin(), out.end());
    return out;
}

} // namespace dempnm::lab
