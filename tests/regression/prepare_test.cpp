// Specimen preparation end to end (the paper's §3 procedure): a 2,000-sphere version of the paper's
// specimen reaches its targets (void ratio, isotropic stress, equilibrium, final friction) with
// every sphere inside the mould and the sampled grading inside the uniform range; the procedure
// gives the same specimen bit for bit on 1 and 2 threads; an unreachable void ratio is an
// InputError naming the reachable range.
#include "dempnm/core/error.hpp"
#include "dempnm/core/parameters.hpp"
#include "dempnm/dem/dem_parameters.hpp"
#include "dempnm/dem/system.hpp"
#include "dempnm/lab/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <gtest/gtest.h>
#include <omp.h>
#include <regex>
#include <string>
#include <vector>

namespace dempnm::lab {
namespace {

constexpr double density = 2710.0; // the paper's silt grains [kg/m³]

/// A System with the paper's contact parameters (Table 1), as `dempnm prepare` sets it up.
dem::System paper_system(double final_friction) {
    dem::System s;
    dem::apply_dem_parameters(ParamSet(dem::dem_schema()), s);
    s.contact.friction = final_friction;
    return s;
}

/// Restores the OpenMP thread count when a test ends, whatever happens in it.
class ThreadCount {
  public:
    explicit ThreadCount(int n) : saved_(omp_get_max_threads()) { omp_set_num_threads(n); }
    ~ThreadCount() { omp_set_num_threads(saved_); }
    ThreadCount(const ThreadCount&) = delete;
    ThreadCount& operator=(const ThreadCount&) = delete;

  private:
    int saved_;
};

/// Mass-median diameter of diameters uniform by number in [a, b]: the mass CDF is
/// F(d) = (d⁴ − a⁴)/(b⁴ − a⁴), so F(d50) = 1/2 gives d50 = ((a⁴ + b⁴)/2)^(1/4).
double uniform_mass_median(double a, double b) {
    return std::pow(0.5 * (std::pow(a, 4) + std::pow(b, 4)), 0.25);
}

/// Standard error of the sample mass median of n diameters uniform by number in [a, b]. The
/// mass-weighted empirical CDF at the median, F̂ = Σ w 1{d ≤ d50} / Σ w with w = d³, has variance
/// E[w² (1{d ≤ d50} − ½)²] / (n E[w]²) = ¼ E[w²] / (n E[w]²) (delta method), and the median's
/// error is that of F̂ divided by the mass density F'(d50) = 4 d50³ / (b⁴ − a⁴).
double uniform_mass_median_standard_error(double a, double b, std::size_t n) {
    const double ew = (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a));  // E[d³]
    const double ew2 = (std::pow(b, 7) - std::pow(a, 7)) / (7.0 * (b - a)); // E[d⁶]
    const double sd_f = std::sqrt(0.25 * ew2 / (static_cast<double>(n) * ew * ew));
    const double d50 = uniform_mass_median(a, b);
    const double density_at_d50 = 4.0 * d50 * d50 * d50 / (std::pow(b, 4) - std::pow(a, 4));
    return sd_f / density_at_d50;
}

// The paper's preparation at 2,000 spheres: default SpecimenParams (e = 0.66 ± 0.01 at 80 ± 2 kPa,
// final friction 0.5, unbalanced-force ratio below 1e-3) and the paper's contact parameters.
TEST(Preparation, PaperSpecimenReachesItsTargets) {
    ThreadCount threads(1);
    SpecimenParams p;
    p.particles = 2000;
    dem::System s = paper_system(p.final_friction);
    const PreparationReport r = prepare_specimen(p, s, density, nullptr);
    const SpecimenMeasures& m = r.final;

    // Targets of the procedure.
    EXPECT_NEAR(m.void_ratio, 0.66, 0.01);
    EXPECT_NEAR(m.axial_stress, 80e3, 2e3);
    EXPECT_NEAR(m.radial_stress, 80e3, 2e3);
    EXPECT_LT(m.unbalanced_force_ratio, 1e-3);
    EXPECT_EQ(s.contact.friction, 0.5);
    // The report is consistent with itself and with the system it describes.
    EXPECT_NEAR(m.porosity, m.void_ratio / (1.0 + m.void_ratio), 1e-12);
    EXPECT_EQ(s.particles.size(), 2000u);
    EXPECT_EQ(r.steps, s.step_count);
    EXPECT_EQ(r.settle_steps + r.compression_steps + r.relax_steps, r.steps);
    EXPECT_GT(m.mechanical_coordination, 4.0) << "a jammed frictional packing at 80 kPa";
    // The friction ladder starts at the highest friction (the loosest state) and lowers it.
    ASSERT_FALSE(r.friction_ladder.empty());
    EXPECT_EQ(r.loosest_void_ratio, r.friction_ladder.front().second);
    EXPECT_GE(r.loosest_void_ratio, m.void_ratio - 0.01);
    EXPECT_LE(r.compression_friction, r.friction_ladder.front().first);
    // Settling ends at rest (issue 8): the bottom platen carries the weight within the load
    // tolerance (the mould is frictionless, so at rest it carries all of it) and the
    // unbalanced-force ratio is below its limit; the gravity's self-weight stress at the bottom
    // is a tenth of the target. The settled deposit is looser than the compressed specimen.
    EXPECT_GT(r.gravity, 0.0);
    EXPECT_NEAR(r.settled_bottom_load_ratio, 1.0, p.settle_load_tolerance);
    EXPECT_LT(r.settled_unbalanced_force_ratio, p.settle_unbalanced_force_ratio);
    EXPECT_EQ(p.gravity_stress_ratio, 0.1);
    EXPECT_GT(r.settled_void_ratio, m.void_ratio);

    // The true stiffness is restored by doubling (7 levels from 1 %), at the final friction, and
    // the specimen survives it: the void ratio moves by the elastic swelling only (Δe ≈ 0.002,
    // well inside the void-ratio tolerance) and the packing stays jammed, its mechanical
    // coordination above the isostatic bound of a frictional packing (D + 1 = 4). (It falls from
    // the nearly frictionless compression's ~5.5 towards that bound: at friction 0.5 fewer
    // contacts carry the load, and the overlaps shrink a hundredfold.)
    EXPECT_EQ(r.restore_steps, 7 * 500);
    EXPECT_NEAR(m.void_ratio, r.before_restore.void_ratio, p.void_ratio_tolerance);
    EXPECT_GT(r.before_restore.mechanical_coordination, m.mechanical_coordination);
    EXPECT_GT(m.mechanical_coordination, 4.0);

    // Homogeneity (issue 8). The core (less one d_max at every wall, where the walls order the
    // spheres into looser layers) is denser than the whole specimen. Each slab and ring lies
    // within three standard deviations of the core's void ratio, the deviation being that of a
    // window holding N spheres placed at random (Poisson): sd(Vs)/Vs = sqrt(E[v²]/E[v]² / N), so
    // sd(e) = (1 + e) sqrt(E[v²]/E[v]² / N). A random packing of hard spheres fluctuates far less
    // than Poisson placement, so a homogeneous specimen cannot fail this; layering from the
    // settling (a denser bottom) or a loose top beyond the statistical scatter would.
    const Homogeneity& h = r.homogeneity;
    EXPECT_EQ(h.boundary_layer, r.grading.d_max);
    EXPECT_LT(h.core_void_ratio, m.void_ratio);
    EXPECT_GT(h.core_void_ratio, 0.4);
    ASSERT_GE(h.slab_void_ratio.size(), 2u);
    ASSERT_GE(h.ring_void_ratio.size(), 2u);
    // E[v²]/E[v]² = E[d⁶]/E[d³]² for d uniform on [a, b].
    const double a = p.d_min, b = p.d_max;
    const double ed3 = (std::pow(b, 4) - std::pow(a, 4)) / (4 * (b - a));
    const double ed6 = (std::pow(b, 7) - std::pow(a, 7)) / (7 * (b - a));
    const double spread = ed6 / (ed3 * ed3);
    auto poisson_sd = [&](double n) { return (1.0 + h.core_void_ratio) * std::sqrt(spread / n); };
    double max_dev = 0.0;
    for (std::size_t k = 0; k < h.slab_void_ratio.size(); ++k) {
        EXPECT_NEAR(h.slab_void_ratio[k], h.core_void_ratio, 3.0 * poisson_sd(h.slab_spheres[k]))
            << "slab " << k;
        max_dev = std::max(max_dev, std::abs(h.slab_void_ratio[k] - h.core_void_ratio));
    }
    EXPECT_DOUBLE_EQ(h.max_slab_deviation, max_dev);
    for (std::size_t k = 0; k < h.ring_void_ratio.size(); ++k)
        EXPECT_NEAR(h.ring_void_ratio[k], h.core_void_ratio, 3.0 * poisson_sd(h.ring_spheres[k]))
            << "ring " << k;
    // Fabric: a unit-trace tensor of the particle contacts.
    EXPECT_NEAR(h.fabric.trace(), 1.0, 1e-12);
    EXPECT_GT(h.fabric_contacts, s.particles.size()); // Z > 2
    EXPECT_GE(h.fabric_anisotropy, 0.0);
    EXPECT_LT(h.fabric_anisotropy, 1.0);

    // Every sphere inside the mould: centre within the radius (the sphere itself may overlap the
    // wall by its contact overlap only) and between the platens.
    ASSERT_EQ(s.cylinders.size(), 1u);
    ASSERT_GE(s.planes.size(), 2u);
    const auto& mould = s.cylinders[0];
    const double z_bottom = s.planes[0].point.z(), z_top = s.planes[1].point.z();
    EXPECT_EQ(m.radius, mould.radius);
    EXPECT_EQ(m.height, z_top - z_bottom);
    std::size_t outside = 0;
    double max_wall_overlap = 0.0;
    for (std::size_t k = 0; k < s.particles.size(); ++k) {
        const Vec3& x = s.particles.position[k];
        const double r_k = s.particles.radius[k];
        const double rho = std::hypot(x.x() - mould.cx, x.y() - mould.cy);
        if (!(rho < mould.radius && x.z() > z_bottom && x.z() < z_top))
            ++outside;
        max_wall_overlap = std::max({max_wall_overlap, rho + r_k - mould.radius,
                                     z_bottom - (x.z() - r_k), x.z() + r_k - z_top});
    }
    EXPECT_EQ(outside, 0u);
    // A wall contact at 80 kPa overlaps by far less than the smallest radius.
    EXPECT_LT(max_wall_overlap, 0.1 * 0.5 * p.d_min);

    // Grading: inside the uniform range, mass median at the analytic value of the uniform-by-number
    // distribution within four standard errors of the sample median (≈ 0.2 µm at n = 2000).
    const GradingFigures& g = r.grading;
    EXPECT_GE(g.d_min, 11.7e-6);
    EXPECT_LE(g.d_max, 34.5e-6);
    const double d50 = uniform_mass_median(p.d_min, p.d_max); // 29.1 µm
    const double se = uniform_mass_median_standard_error(p.d_min, p.d_max, 2000);
    EXPECT_NEAR(g.d50, d50, 4.0 * se);
    EXPECT_LT(g.d10, g.d30);
    EXPECT_LT(g.d30, g.d50);
    EXPECT_LT(g.d50, g.d60);
    EXPECT_GE(g.d10, g.d_min);
    EXPECT_LE(g.d60, g.d_max);
    // The spheres carry the sampled diameters.
    double r_min = 1e300, r_max = 0.0;
    for (double rr : s.particles.radius) {
        r_min = std::min(r_min, rr);
        r_max = std::max(r_max, rr);
    }
    EXPECT_EQ(2.0 * r_min, g.d_min);
    EXPECT_EQ(2.0 * r_max, g.d_max);
}

// A small, quick preparation: densest state (one compression at friction 0), looser tolerances.
SpecimenParams small_params(std::int64_t particles) {
    SpecimenParams p;
    p.particles = particles;
    p.seed = 7;
    p.target_void_ratio = 0.0;
    p.stress_tolerance = 8e3;
    p.final_unbalanced_force_ratio = 2e-2;
    p.settle_unbalanced_force_ratio = 5.0;
    p.settle_load_tolerance = 1.0; // quick: settling ends after one fall time
    return p;
}

void expect_same_measures(const SpecimenMeasures& a, const SpecimenMeasures& b) {
    EXPECT_EQ(a.volume, b.volume);
    EXPECT_EQ(a.solid_volume, b.solid_volume);
    EXPECT_EQ(a.void_ratio, b.void_ratio);
    EXPECT_EQ(a.porosity, b.porosity);
    EXPECT_EQ(a.axial_stress, b.axial_stress);
    EXPECT_EQ(a.radial_stress, b.radial_stress);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.radius, b.radius);
    EXPECT_EQ(a.width_x, b.width_x);
    EXPECT_EQ(a.width_y, b.width_y);
    EXPECT_EQ(a.unbalanced_force_ratio, b.unbalanced_force_ratio);
    EXPECT_EQ(a.coordination, b.coordination);
    EXPECT_EQ(a.mechanical_coordination, b.mechanical_coordination);
}

void expect_same_report(const PreparationReport& a, const PreparationReport& b) {
    expect_same_measures(a.final, b.final);
    EXPECT_EQ(a.grading.d10, b.grading.d10);
    EXPECT_EQ(a.grading.d30, b.grading.d30);
    EXPECT_EQ(a.grading.d50, b.grading.d50);
    EXPECT_EQ(a.grading.d60, b.grading.d60);
    EXPECT_EQ(a.grading.d_min, b.grading.d_min);
    EXPECT_EQ(a.grading.d_max, b.grading.d_max);
    EXPECT_EQ(a.compression_friction, b.compression_friction);
    EXPECT_EQ(a.loosest_void_ratio, b.loosest_void_ratio);
    EXPECT_EQ(a.settled_void_ratio, b.settled_void_ratio);
    EXPECT_EQ(a.settled_bottom_load_ratio, b.settled_bottom_load_ratio);
    EXPECT_EQ(a.gravity, b.gravity);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.settle_steps, b.settle_steps);
    EXPECT_EQ(a.compression_steps, b.compression_steps);
    EXPECT_EQ(a.relax_steps, b.relax_steps);
    EXPECT_EQ(a.friction_ladder, b.friction_ladder);
    // `seconds` is wall-clock time: the only field allowed to differ.
}

struct SmallRun {
    dem::System system;
    PreparationReport report;
};

SmallRun prepare_small(const SpecimenParams& p, int threads) {
    ThreadCount t(threads);
    SmallRun run{paper_system(p.final_friction), {}};
    run.report = prepare_specimen(p, run.system, density, nullptr);
    return run;
}

// Same case and seed on 1 and 2 threads: the same specimen bit for bit (README: "the results are
// bit-identical for any T"). 800 spheres keeps it quick: the Verlet-list build always runs in
// parallel, and the compressed packing's ~2,500 candidate pairs exceed the engine's threshold for
// running the pair-force loop in parallel (dem/system.cpp: 2,048; the per-particle loops stay
// serial below it, and they hold no cross-particle reduction).
TEST(Preparation, BitIdenticalOnOneAndTwoThreads) {
    const SpecimenParams p = small_params(800);
    const SmallRun one = prepare_small(p, 1);
    const SmallRun two = prepare_small(p, 2);

    const auto& a = one.system.particles;
    const auto& b = two.system.particles;
    ASSERT_EQ(a.size(), b.size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
        if (a.position[k] != b.position[k] || a.velocity[k] != b.velocity[k] ||
            a.radius[k] != b.radius[k])
            ++differ;
    EXPECT_EQ(differ, 0u) << "spheres whose state differs between 1 and 2 threads";
    ASSERT_EQ(one.system.planes.size(), two.system.planes.size());
    for (std::size_t w = 0; w < one.system.planes.size(); ++w)
        EXPECT_EQ(one.system.planes[w].point, two.system.planes[w].point) << "wall " << w;
    ASSERT_EQ(one.system.cylinders.size(), 1u);
    ASSERT_EQ(two.system.cylinders.size(), 1u);
    EXPECT_EQ(one.system.cylinders[0].radius, two.system.cylinders[0].radius);
    EXPECT_EQ(one.system.step_count, two.system.step_count);
    EXPECT_EQ(one.system.time, two.system.time);
    expect_same_report(one.report, two.report);

    // The densest state was reached at friction 0 and relaxed at the final friction.
    EXPECT_EQ(one.report.compression_friction, 0.0);
    EXPECT_EQ(one.system.contact.friction, p.final_friction);
    EXPECT_NEAR(one.report.final.axial_stress, p.target_stress, p.stress_tolerance);
    EXPECT_NEAR(one.report.final.radial_stress, p.target_stress, p.stress_tolerance);
}

/// The numbers after "reachable void ratios are" in a preparation's error message.
std::vector<double> reachable_range(const std::string& message) {
    const std::regex re(R"(reachable void ratios are (below )?([0-9.eE+-]+)( to ([0-9.eE+-]+))?)");
    std::smatch m;
    if (!std::regex_search(message, m, re))
        return {};
    std::vector<double> out{std::stod(m[2].str())};
    if (m[4].matched)
        out.push_back(std::stod(m[4].str()));
    return out;
}

// e = 0.30 is denser than any packing of this grading: compressed at friction 0 (the densest state
// of the procedure) it stays far looser. The error names the reachable range, which excludes 0.30.
TEST(Preparation, UnreachableDenseTargetNamesTheReachableRange) {
    ThreadCount threads(1);
    SpecimenParams p = small_params(300);
    p.target_void_ratio = 0.30;
    dem::System s = paper_system(p.final_friction);
    try {
        (void)prepare_specimen(p, s, density, nullptr);
        FAIL() << "expected an InputError for target_void_ratio = 0.30";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("compression.target_void_ratio"), std::string::npos) << msg;
        EXPECT_NE(msg.find("0.3"), std::string::npos) << msg;
        const std::vector<double> range = reachable_range(msg);
        ASSERT_EQ(range.size(), 2u) << msg;
        EXPECT_LT(range[0], range[1]) << msg;
        EXPECT_GT(range[0], p.target_void_ratio + p.void_ratio_tolerance) << msg;
        // A random packing of spheres has a void ratio of at least that of the random close
        // packing of its spheres (≈ 0.5 for equal spheres; polydispersity lowers it a little).
        EXPECT_GT(range[0], 0.4) << msg;
    }
}

// e = 3 is looser than the first (highest-friction) compression can hold.
TEST(Preparation, UnreachableLooseTargetNamesTheReachableRange) {
    ThreadCount threads(1);
    SpecimenParams p = small_params(300);
    p.target_void_ratio = 3.0;
    dem::System s = paper_system(p.final_friction);
    try {
        (void)prepare_specimen(p, s, density, nullptr);
        FAIL() << "expected an InputError for target_void_ratio = 3";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("compression.target_void_ratio"), std::string::npos) << msg;
        const std::vector<double> range = reachable_range(msg);
        ASSERT_EQ(range.size(), 1u) << msg;
        EXPECT_LT(range[0], p.target_void_ratio) << msg;
        EXPECT_GT(range[0], 0.4) << msg;
    }
}

} // namespace
} // namespace dempnm::lab
