#include "dempnm/lab/swrc_test_packing.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/core/rng.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::lab {
namespace {

// Uniform cell grid over the specimen's bounding box (cells ≥ the largest diameter).
struct Grid {
    Vec3 origin;
    double cell;
    std::array<int, 3> dims;
    std::vector<int> head, next;
    int index(const Vec3& p, int a) const {
        return std::clamp(static_cast<int>((p[a] - origin[a]) / cell), 0, dims[a] - 1);
    }
    void build(const std::vector<Vec3>& pos) {
        head.assign(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], -1);
        next.assign(pos.size(), -1);
        for (std::size_t i = 0; i < pos.size(); ++i) {
            const int c =
                (index(pos[i], 2) * dims[1] + index(pos[i], 1)) * dims[0] + index(pos[i], 0);
            next[i] = head[c];
            head[c] = static_cast<int>(i);
        }
    }
};

} // namespace

TestPacking generate_test_packing(const TestPackingOptions& o) {
    if (o.count < 4)
        throw InputError("test packing: at least 4 spheres are needed");
    if (!(o.d_min > 0.0 && o.d_max >= o.d_min))
        throw InputError("test packing: expected 0 < d_min <= d_max");
    if (!(o.porosity >= 0.3 && o.porosity <= 0.9))
        throw InputError("test packing: porosity must be in [0.3, 0.9]");
    Rng rng(o.seed);
    TestPacking out;
    const std::size_t n = o.count;
    out.radii.resize(n);
    double v_solid = 0.0;
    for (auto& r : out.radii) {
        r = 0.5 * rng.uniform(o.d_min, o.d_max);
        v_solid += 4.0 / 3.0 * pi * r * r * r;
    }
    const double volume = v_solid / (1.0 - o.porosity);
    pnm::Specimen& s = out.specimen;
    s.axis = 2;
    double side = 0.0, radius = 0.0;
    if (o.cylinder) {
        radius = 0.5 * std::cbrt(4.0 * volume / pi);
        s.shape = pnm::SpecimenShape::cylinder;
        s.centre = {0.0, 0.0};
        s.radius = radius;
        s.axial_min = 0.0;
        s.axial_max = 2.0 * radius;
        side = 2.0 * radius;
    } else {
        side = std::cbrt(volume);
        s.shape = pnm::SpecimenShape::box;
        s.box_min = Vec3::Zero();
        s.box_max = Vec3::Constant(side);
    }
    const Vec3 lo = o.cylinder ? Vec3(-radius, -radius, 0.0) : Vec3::Zero();
    out.centres.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        Vec3 p;
        do {
            p = lo + Vec3(rng.uniform(), rng.uniform(), rng.uniform()) * side;
        } while (o.cylinder && std::hypot(p.x(), p.y()) > radius);
        out.centres[i] = p;
    }
    const double r_max = *std::max_element(out.radii.begin(), out.radii.end());
    Grid grid;
    grid.origin = lo;
    grid.cell = 2.0 * r_max;
    for (int a = 0; a < 3; ++a)
        grid.dims[a] = std::max(1, static_cast<int>(side / grid.cell));
    grid.cell = side / std::min({grid.dims[0], grid.dims[1], grid.dims[2]});
    for (int a = 0; a < 3; ++a)
        grid.dims[a] = std::max(1, static_cast<int>(std::ceil(side / grid.cell)));

    const auto keep_inside = [&](Vec3& p, double r) {
        if (o.cylinder) {
            const double rho = std::hypot(p.x(), p.y());
            if (rho > radius - r && rho > 0.0) {
                p.x() *= (radius - r) / rho;
                p.y() *= (radius - r) / rho;
            }
            p.z() = std::clamp(p.z(), r, side - r);
        } else {
            for (int a = 0; a < 3; ++a)
                p[a] = std::clamp(p[a], r, side - r);
        }
    };
    double worst = 0.0;
    for (int stage = 1; stage <= o.growth_stages; ++stage) {
        const double scale = 0.7 + 0.3 * stage / o.growth_stages;
        const int sweeps = stage == o.growth_stages ? 10 * o.sweeps_per_stage : o.sweeps_per_stage;
        for (int sweep = 0; sweep < sweeps; ++sweep) {
            grid.build(out.centres);
            worst = 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                const double ri = scale * out.radii[i];
                const int cx = grid.index(out.centres[i], 0), cy = grid.index(out.centres[i], 1),
                          cz = grid.index(out.centres[i], 2);
                for (int z = std::max(0, cz - 1); z <= std::min(grid.dims[2] - 1, cz + 1); ++z)
                    for (int y = std::max(0, cy - 1); y <= std::min(grid.dims[1] - 1, cy + 1); ++y)
                        for (int x = std::max(0, cx - 1); x <= std::min(grid.dims[0] - 1, cx + 1);
                             ++x)
                            for (int j = grid.head[(z * grid.dims[1] + y) * grid.dims[0] + x];
                                 j >= 0; j = grid.next[j]) {
                                if (static_cast<std::size_t>(j) <= i)
                                    continue;
                                const double rj = scale * out.radii[j];
                                Vec3 d = out.centres[j] - out.centres[i];
                                const double dist = d.norm();
                                const double overlap = ri + rj - dist;
                                if (overlap <= 0.0)
                                    continue;
                                worst = std::max(worst, overlap / std::min(ri, rj));
                                if (dist > 0.0)
                                    d /= dist;
                                else
                                    d = Vec3::UnitX();
                                // Push apart (over-relaxed: to a gap equal to the overlap), the
                                // lighter sphere moving more.
                                const double mi = ri * ri * ri, mj = rj * rj * rj;
                                const double push = 2.0 * overlap;
                                out.centres[i] -= d * push * mj / (mi + mj);
                                out.centres[j] += d * push * mi / (mi + mj);
                            }
                keep_inside(out.centres[i], ri);
            }
            for (std::size_t i = 0; i < n; ++i)
                keep_inside(out.centres[i], scale * out.radii[i]);
            if (worst < 1e-4)
                break;
        }
    }
    out.max_overlap = worst;
    out.porosity = 1.0 - v_solid / s.volume();
    return out;
}

} // namespace dempnm::lab
