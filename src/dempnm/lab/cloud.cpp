#include "dempnm/lab/cloud.hpp"

#include "dempnm/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace dempnm::lab {
namespace {

struct HashGrid {
    double cell;
    std::unordered_map<std::int64_t, std::vector<std::size_t>> cells;
    static std::int64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
        return (x + (1 << 20)) | ((y + (1 << 20)) << 21) | ((z + (1 << 20)) << 42);
    }
    std::int64_t c(double v) const { return static_cast<std::int64_t>(std::floor(v / cell)); }
};

} // namespace

Cloud generate_cloud(const std::vector<double>& radii, CloudRegion region, Rng& rng) {
    if (radii.empty()) throw InputError("cloud: no particles to place");
    const std::size_t n = radii.size();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });
    const double rmax = radii[order.front()];
    if (region.cylinder ? region.radius <= rmax
                        : (region.half_x <= rmax || region.half_y <= rmax))
        throw InputError("cloud: the mould is narrower than the largest particle");
    HashGrid grid{2.0 * rmax, {}};
    Cloud cloud;
    cloud.centres.assign(n, Vec3::Zero());
    cloud.radii = radii;
    double height = region.height;
    const int attempts = 2000;
    for (std::size_t idx : order) {
        const double r = radii[idx];
        bool placed = false;
        while (!placed) {
            for (int a = 0; a < attempts && !placed; ++a) {
                Vec3 p;
                if (region.cylinder) {
                    const double rr = region.radius - r;
                    // uniform in the disc
                    const double u = std::sqrt(rng.uniform()) * rr;
                    const double t = 2.0 * pi * rng.uniform();
                    p = Vec3(u * std::cos(t), u * std::sin(t), 0.0);
                } else {
                    p = Vec3(rng.uniform(-region.half_x + r, region.half_x - r),
                             rng.uniform(-region.half_y + r, region.half_y - r), 0.0);
                }
                if (height < 2.0 * r) height = 2.0 * r;
                p.z() = region.z_min + rng.uniform(r, height - r);
                const std::int64_t cx = grid.c(p.x()), cy = grid.c(p.y()), cz = grid.c(p.z());
                bool ok = true;
                for (std::int64_t z = cz - 1; z <= cz + 1 && ok; ++z)
                    for (std::int64_t y = cy - 1; y <= cy + 1 && ok; ++y)
                        for (std::int64_t x = cx - 1; x <= cx + 1 && ok; ++x) {
                            auto it = grid.cells.find(HashGrid::key(x, y, z));
                            if (it == grid.cells.end()) continue;
                            for (std::size_t q : it->second) {
                                const double s = r + radii[q];
                                if ((cloud.centres[q] - p).squaredNorm() < s * s) {
                                    ok = false;
                                    break;
                                }
                            }
                        }
                if (ok) {
                    cloud.centres[idx] = p;
                    grid.cells[HashGrid::key(cx, cy, cz)].push_back(idx);
                    placed = true;
                }
            }
            if (!placed) height *= 1.05; // crowded: give the cloud more room on top
        }
    }
    cloud.height = height;
    return cloud;
}

} // namespace dempnm::lab
