#include "dempnm/lab/specimen_test.hpp"

#include "dempnm/core/error.hpp"
#include "dempnm/dem/measure.hpp"
#include "dempnm/io/checkpoint.hpp"
#include "dempnm/lab/triaxial.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace dempnm::lab {

dem::System read_prepared_specimen(const std::filesystem::path& dir) {
    const auto ckpt = dir / "specimen.checkpoint";
    if (!std::filesystem::exists(ckpt))
        throw InputError("--specimen " + dir.string() +
                         ": no specimen.checkpoint (expected a 'dempnm prepare' run folder)");
    dem::System s;
    io::load_checkpoint(ckpt, s);
    return s;
}

double largest_axial_strain(const dem::System& s) {
    double d_max = 0.0;
    for (double r : s.particles.radius)
        d_max = std::max(d_max, 2.0 * r);
    const double h = s.planes.at(1).point.z() - s.planes.at(0).point.z();
    return 1.0 - 5.0 * d_max / h;
}

double d50_of(const dem::ParticleStore& ps) {
    std::vector<std::pair<double, double>> dm;
    double total = 0.0;
    for (std::size_t k = 0; k < ps.size(); ++k) {
        dm.emplace_back(2.0 * ps.radius[k], ps.mass[k]);
        total += ps.mass[k];
    }
    std::sort(dm.begin(), dm.end());
    double acc = 0.0;
    for (const auto& [d, m] : dm) {
        acc += m;
        if (acc >= 0.5 * total)
            return d;
    }
    return dm.empty() ? 0.0 : dm.back().first;
}

double solid_volume_of(const dem::ParticleStore& ps) {
    double v = 0.0;
    for (double r : ps.radius)
        v += 4.0 / 3.0 * pi * r * r * r;
    return v;
}

double grain_density_of(const dem::ParticleStore& ps) {
    if (ps.size() == 0)
        return 0.0;
    return ps.mass[0] / (4.0 / 3.0 * pi * std::pow(ps.radius[0], 3));
}

StressSplit split_stress(const dem::System& s, double volume, const WaterCoupling* water,
                         const Mat3* boundary_moment) {
    StressSplit r;
    Mat3 lw = dem::love_weber_stress(s, volume);
    if (boundary_moment != nullptr)
        lw += *boundary_moment / volume;
    if (water != nullptr) {
        lw -= water->capillary_stress(s, volume);
        const Mat3 w = water->water_stress(s, volume);
        r.water_axial = -w(2, 2);
        r.water_radial = -0.5 * (w(0, 0) + w(1, 1));
        r.degree_of_saturation = water->degree_of_saturation();
    }
    r.contact_axial = -lw(2, 2);
    r.contact_radial = -0.5 * (lw(0, 0) + lw(1, 1));
    return r;
}

} // namespace dempnm::lab
