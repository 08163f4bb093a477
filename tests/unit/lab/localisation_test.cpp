// The localisation measure (lab/localisation.hpp) against fields whose answer is known: an affine
// displacement gives every particle the imposed strain; a band of high shear is found with its
// orientation; independent noise and a mid-height slab are told apart from a band.
#include "dempnm/io/vtk.hpp"
#include "dempnm/lab/localisation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

namespace dempnm::lab {
namespace {

namespace fs = std::filesystem;

// Points on a jittered cubic lattice of spacing d inside a cylinder of radius R, height H.
ParticleFrame cylinder_frame(double radius, double height, double d, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.2 * d, 0.2 * d);
    ParticleFrame f;
    std::int64_t id = 0;
    for (double z = 0.5 * d; z < height; z += d)
        for (double y = -radius; y <= radius; y += d)
            for (double x = -radius; x <= radius; x += d) {
                if (x * x + y * y > radius * radius)
                    continue;
                f.x.emplace_back(x + jitter(rng), y + jitter(rng), z + jitter(rng));
                f.radius.push_back(0.5 * d);
                f.id.push_back(id++);
            }
    return f;
}

Mat3 triaxial_gradient(double ea, double er) {
    Mat3 g = Mat3::Zero();
    g(0, 0) = g(1, 1) = er;
    g(2, 2) = -ea;
    return g;
}

TEST(Localisation, AffineFieldGivesTheImposedStrainEverywhere) {
    const ParticleFrame a = cylinder_frame(6.0, 20.0, 1.0, 1);
    ParticleFrame b = a;
    const Mat3 g = triaxial_gradient(0.02, 0.006);
    for (Vec3& x : b.x)
        x += g * x + Vec3(0.3, -0.1, 0.05); // a rigid translation changes nothing
    const LocalStrainField f = local_strain(a, b, 1.75);
    // Closed form: eps = diag(er, er, -ea): eps_q = 2/3 (ea + er), eps_v (compression +) = ea −
    // 2er.
    const double q = 2.0 / 3.0 * (0.02 + 0.006), v = 0.02 - 2 * 0.006;
    EXPECT_NEAR(f.specimen_shear, q, 1e-12);
    EXPECT_NEAR(f.specimen_volumetric, v, 1e-12);
    std::size_t valid = 0;
    for (std::size_t i = 0; i < f.shear.size(); ++i) {
        if (!f.valid[i])
            continue;
        ++valid;
        EXPECT_NEAR(f.shear[i], q, 1e-12);
        EXPECT_NEAR(f.volumetric[i], v, 1e-12);
    }
    // The boundary layer (one-sided neighbourhoods) is left out, the core kept.
    EXPECT_GT(valid, f.shear.size() * 3 / 4);
    EXPECT_LT(valid, f.shear.size());
    // A uniform field has no pattern.
    EXPECT_EQ(find_band(f, BandParams{}).pattern, "uniform");
}

// A field of local shear: `base` everywhere, `inside` in the slab |n·(x − c)| < w/2.
LocalStrainField slab_field(const ParticleFrame& a, const Vec3& n, double w, double base,
                            double inside, unsigned seed) {
    LocalStrainField f;
    f.x = a.x;
    f.id = a.id;
    f.radius = a.radius;
    f.mean_diameter = 1.0;
    Vec3 c = Vec3::Zero();
    for (const Vec3& x : a.x)
        c += x;
    c /= static_cast<double>(a.x.size());
    std::mt19937 rng(seed);
    std::lognormal_distribution<double> noise(0.0, 0.5); // local strains are skewed, like DEM's
    for (const Vec3& x : a.x) {
        const bool in = std::abs(n.dot(x - c)) < 0.5 * w;
        f.shear.push_back((in ? inside : base) * noise(rng));
        f.volumetric.push_back(in ? -0.01 : 0.0); // the band dilates
        f.valid.push_back(1);
    }
    return f;
}

TEST(Localisation, FindsAnInclinedBandAndItsOrientation) {
    const ParticleFrame a = cylinder_frame(11.0, 45.0, 1.0, 2);
    const double dip = 60.0 * std::numbers::pi / 180.0, az = 30.0 * std::numbers::pi / 180.0;
    const Vec3 n(std::sin(dip) * std::cos(az), std::sin(dip) * std::sin(az), std::cos(dip));
    const BandSearch b = find_band(slab_field(a, n, 6.0, 1.0, 3.0, 3), BandParams{});
    EXPECT_EQ(b.pattern, "shear band");
    EXPECT_NEAR(b.dip_deg, 60.0, 5.0);
    EXPECT_NEAR(b.azimuth_deg, 30.0, 10.0);
    EXPECT_GT(b.contrast, 1.5);
    EXPECT_GT(b.contrast, b.noise_max);
    EXPECT_GT(b.shear_inside, 2.0 * b.shear_outside);
    EXPECT_LT(b.volumetric_inside, b.volumetric_outside); // dilation inside
}

TEST(Localisation, IndependentNoiseIsUniformAndAMidHeightSlabIsBulging) {
    const ParticleFrame a = cylinder_frame(11.0, 45.0, 1.0, 4);
    const BandSearch noise =
        find_band(slab_field(a, Vec3::UnitZ(), 6.0, 1.0, 1.0, 5), BandParams{});
    EXPECT_EQ(noise.pattern, "uniform");
    EXPECT_LT(noise.contrast, 1.5);
    const BandSearch bulge =
        find_band(slab_field(a, Vec3::UnitZ(), 12.0, 1.0, 2.5, 6), BandParams{});
    EXPECT_EQ(bulge.pattern, "bulging");
    EXPECT_LT(bulge.dip_deg, 10.0);
}

TEST(Localisation, AnalysesARunFolderAndWritesItsFiles) {
    const fs::path dir = fs::temp_directory_path() / "dempnm_localisation_test";
    fs::remove_all(dir);
    fs::create_directories(dir / "vtk");
    const ParticleFrame a = cylinder_frame(5.0, 20.0, 1.0, 7);
    io::PvdSeries series(dir / "particles.pvd");
    for (int k = 0; k < 3; ++k) {
        ParticleFrame f = a;
        const Mat3 g = triaxial_gradient(0.02 * k, 0.008 * k);
        for (Vec3& x : f.x)
            x += g * x;
        io::VtkMesh mesh = io::point_cloud(f.x);
        std::vector<double> id(f.id.begin(), f.id.end());
        mesh.point_data.push_back(io::scalar_array("id", id));
        mesh.point_data.push_back(io::scalar_array("radius", f.radius));
        const std::string name = "vtk/particles_00000" + std::to_string(k) + ".vtu";
        io::write_vtu(dir / name, mesh);
        series.add(0.02 * k, name);
    }
    LocalisationParams p;
    p.critical_window = 0.02;
    const auto rows = analyse_localisation(dir, p);
    ASSERT_EQ(rows.size(), 4u); // two intervals, the whole shear, the critical window
    EXPECT_EQ(rows[2].kind, "whole");
    EXPECT_EQ(rows[3].kind, "critical");
    EXPECT_DOUBLE_EQ(rows[3].strain_from, 0.02);
    // The whole shear: the gradient from snapshot 0 to 2 is diag(er, er, −ea) at k = 2.
    EXPECT_NEAR(rows[2].specimen_shear, 2.0 / 3.0 * (0.04 + 0.016), 1e-12);
    for (const auto& r : rows)
        EXPECT_EQ(r.band.pattern, "uniform");
    for (const char* f : {"localisation.csv", "localisation.json", "strain.pvd",
                          "vtk/strain_000001.vtu", "vtk/strain_000002.vtu"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    fs::remove_all(dir);
}

TEST(Localisation, AFolderWithoutSnapshotsIsAClearError) {
    const fs::path dir = fs::temp_directory_path() / "dempnm_localisation_empty";
    fs::create_directories(dir);
    try {
        analyse_localisation(dir, LocalisationParams{});
        FAIL() << "expected an InputError";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("particles.pvd"), std::string::npos) << e.what();
    }
    fs::remove_all(dir);
}

} // namespace
} // namespace dempnm::lab
