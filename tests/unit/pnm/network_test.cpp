// PoreNetwork extraction: volume closure, maps, boundaries, hidden spheres and bad input.
#include "dempnm/core/error.hpp"
#include "dempnm/core/parallel.hpp"
#include "dempnm/lab/swrc_test_packing.hpp"
#include "dempnm/pnm/network.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <string>

namespace dempnm::pnm {
namespace {

const lab::TestPacking& box_packing() {
    static const lab::TestPacking p = [] {
        lab::TestPackingOptions o;
        o.count = 700;
        o.porosity = 0.42;
        o.seed = 7;
        o.growth_stages = 8; // a quick packing is enough here
        o.sweeps_per_stage = 20;
        return lab::generate_test_packing(o);
    }();
    return p;
}

const lab::TestPacking& cylinder_packing() {
    static const lab::TestPacking p = [] {
        lab::TestPackingOptions o;
        o.count = 900;
        o.porosity = 0.42;
        o.cylinder = true;
        o.seed = 11;
        o.growth_stages = 8; // a quick packing is enough here
        o.sweeps_per_stage = 20;
        return lab::generate_test_packing(o);
    }();
    return p;
}

std::array<RegionVertex, 4> region(const PoreNetwork& n, std::span<const Vec3> c,
                                   std::span<const double> r, std::size_t p) {
    std::array<RegionVertex, 4> reg{};
    for (int i = 0; i < 4; ++i) {
        const Index v = n.pore_vertices[p][i];
        if (is_wall_vertex(v)) {
            reg[i].is_wall = true;
            reg[i].wall = n.specimen.wall(wall_of_vertex(v));
        } else {
            reg[i].centre = c[v];
            reg[i].radius = r[v];
        }
    }
    return reg;
}

std::string error_of(std::span<const Vec3> c, std::span<const double> r, const Specimen& s,
                     const NetworkOptions& o = {}) {
    try {
        build_pore_network(c, r, s, o);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

Specimen unit_box() {
    Specimen s;
    s.box_min = Vec3::Zero();
    s.box_max = Vec3::Ones();
    return s;
}

// The pore regions tile the box exactly and each sphere's corner solid angles over its pores add
// up to 4π, so Σ V_pore + Σ 4/3 π r³ = V_box holds exactly in exact arithmetic. What is left is
// floating-point rounding, ~1e-16 per term; 1e-10 of the box volume is a wide margin that still
// catches any missing or doubled region (one small pore is ~1e-4 of the box here).
TEST(PnmNetwork, PoreAndSolidVolumesFillTheBox) {
    const auto& pk = box_packing();
    const PoreNetwork n = build_pore_network(pk.centres, pk.radii, pk.specimen);
    double pores = 0.0, regions = 0.0;
    for (std::size_t p = 0; p < n.pore_count(); ++p) {
        pores += n.pore_volume[p];
        regions += n.pore_region_volume[p];
    }
    const double box = pk.specimen.volume();
    EXPECT_EQ(n.hidden_sphere_count, 0u);
    EXPECT_NEAR(regions, box, 1e-10 * box);
    EXPECT_NEAR(pores - n.stats.clamped_volume + n.solid_volume, box, 1e-10 * box);
    EXPECT_NEAR((pores - n.stats.clamped_volume) / box, pk.porosity, 1e-9);
    EXPECT_EQ(n.stats.dropped_cells, 0u);
}

TEST(PnmNetwork, SolidAnglesAroundEverySphereAddUpToFourPi) {
    const auto& pk = box_packing();
    const PoreNetwork n = build_pore_network(pk.centres, pk.radii, pk.specimen);
    for (std::size_t i = 0; i < pk.centres.size(); ++i) {
        double omega = 0.0;
        for (Index p : n.pores_of_particle(static_cast<Index>(i))) {
            const auto reg = region(n, pk.centres, pk.radii, p);
            for (int k = 0; k < 4; ++k)
                if (n.pore_vertices[p][k] == static_cast<Index>(i))
                    omega += region_solid_angle(reg, k);
        }
        ASSERT_NEAR(omega, 4 * pi, 1e-10) << "sphere " << i;
    }
}

TEST(PnmNetwork, RegularTetrahedronInsideABox) {
    const double k = 1.0 / std::sqrt(2.0);
    const std::vector<Vec3> c{
        Vec3(k, k, k) + Vec3::Constant(5), Vec3(k, -k, -k) + Vec3::Constant(5),
        Vec3(-k, k, -k) + Vec3::Constant(5), Vec3(-k, -k, k) + Vec3::Constant(5)};
    const std::vector<double> r(4, 1.0);
    Specimen s;
    s.box_min = Vec3::Zero();
    s.box_max = Vec3::Constant(10);
    const PoreNetwork n = build_pore_network(c, r, s);
    int found = 0;
    for (std::size_t p = 0; p < n.pore_count(); ++p) {
        bool real = true;
        for (Index v : n.pore_vertices[p])
            real = real && !is_wall_vertex(v);
        if (!real)
            continue;
        ++found;
        EXPECT_NEAR(n.pore_volume[p], 2 * std::sqrt(2.0) / 3 - 4 * std::acos(23.0 / 27.0) / 3,
                    1e-12);
        EXPECT_NEAR(n.pore_inscribed_radius[p], std::sqrt(6.0) / 2 - 1, 1e-12);
        EXPECT_EQ(n.pore_boundary[p], 0);
        for (Index t : n.pore_throats[p]) {
            ASSERT_GE(t, 0);
            EXPECT_NEAR(n.throat_inscribed_radius[t], 2 / std::sqrt(3.0) - 1, 1e-12);
            EXPECT_NEAR(n.throat_void_area[t], std::sqrt(3.0) - pi / 2, 1e-12);
            EXPECT_NEAR(n.throat_msp_radius[t], 0.08834, 0.5e-5);
            EXPECT_NEAR(n.throat_entry_pressure[t], 0.0728 / n.throat_msp_radius[t], 1e-9);
        }
    }
    EXPECT_EQ(found, 1);
    double pores = 0.0;
    for (double v : n.pore_volume)
        pores += v;
    EXPECT_NEAR(pores + n.solid_volume, 1000.0, 1e-9);
}

TEST(PnmNetwork, MapsAreConsistent) {
    const auto& pk = box_packing();
    const PoreNetwork n = build_pore_network(pk.centres, pk.radii, pk.specimen);
    std::size_t real_vertices = 0;
    for (std::size_t t = 0; t < n.throat_count(); ++t) {
        for (Index v : n.throat_vertices[t]) {
            if (is_wall_vertex(v))
                continue;
            ++real_vertices;
            const auto around = n.throats_of_particle(v);
            EXPECT_NE(std::find(around.begin(), around.end(), static_cast<Index>(t)), around.end());
        }
        // The throat is the facet shared by its two pores.
        for (Index p : n.throat_pores[t]) {
            const auto& pt = n.pore_throats[p];
            EXPECT_NE(std::find(pt.begin(), pt.end(), static_cast<Index>(t)), pt.end());
        }
        EXPECT_LE(n.throat_msp_radius[t], n.throat_inscribed_radius[t]);
        EXPECT_GT(n.throat_msp_radius[t], 0.0);
    }
    EXPECT_EQ(n.particle_throats.size(), real_vertices);
    for (std::size_t p = 0; p < n.pore_count(); ++p) {
        unsigned walls = 0;
        for (Index v : n.pore_vertices[p])
            if (is_wall_vertex(v))
                walls |= 1u << wall_of_vertex(v);
        EXPECT_EQ(n.pore_boundary[p], walls) << "box pores are flagged by their walls only";
        for (int j = 0; j < 4; ++j) {
            const Index t = n.pore_throats[p][j];
            if (t < 0)
                continue;
            const auto& tp = n.throat_pores[t];
            EXPECT_TRUE(tp[0] == static_cast<Index>(p) || tp[1] == static_cast<Index>(p));
        }
    }
}

TEST(PnmNetwork, DeterministicWhateverTheThreadCount) {
    const auto& pk = box_packing();
    const int threads = thread_count();
    set_thread_count(1);
    const PoreNetwork a = build_pore_network(pk.centres, pk.radii, pk.specimen);
    set_thread_count(2);
    const PoreNetwork b = build_pore_network(pk.centres, pk.radii, pk.specimen);
    set_thread_count(threads);
    EXPECT_EQ(a.pore_vertices, b.pore_vertices);
    EXPECT_EQ(a.pore_volume, b.pore_volume);
    EXPECT_EQ(a.throat_entry_pressure, b.throat_entry_pressure);
    EXPECT_EQ(a.particle_throats, b.particle_throats);
    EXPECT_EQ(a.throat_msp_radius, b.throat_msp_radius);
    EXPECT_EQ(a.pore_inscribed_radius, b.pore_inscribed_radius);
}

TEST(PnmNetwork, HiddenSphereIsCountedAsSolid) {
    auto pk = box_packing();
    // A small sphere well inside a big one has an empty power cell.
    const std::size_t big = static_cast<std::size_t>(
        std::max_element(pk.radii.begin(), pk.radii.end()) - pk.radii.begin());
    pk.centres.push_back(pk.centres[big] + Vec3(0.2 * pk.radii[big], 0, 0));
    pk.radii.push_back(0.3 * pk.radii[big]);
    const PoreNetwork n = build_pore_network(pk.centres, pk.radii, pk.specimen);
    EXPECT_EQ(n.hidden_sphere_count, 1u);
    EXPECT_EQ(n.sphere_hidden.back(), 1);
    EXPECT_TRUE(n.throats_of_particle(static_cast<Index>(pk.radii.size() - 1)).empty());
    double pores = 0.0;
    for (double v : n.pore_volume)
        pores += v;
    const double box = pk.specimen.volume();
    EXPECT_NEAR(pores - n.stats.clamped_volume + n.solid_volume, box, 1e-10 * box);
}

TEST(PnmNetwork, CylinderLateralSurfaceHasNoHullSlivers) {
    const auto& pk = cylinder_packing();
    const PoreNetwork n = build_pore_network(pk.centres, pk.radii, pk.specimen);
    const NetworkOptions o;
    const double r_max = *std::max_element(pk.radii.begin(), pk.radii.end());
    EXPECT_GT(n.stats.dropped_cells, 0u);
    std::size_t lateral = 0, top = 0, bottom = 0;
    double regions = 0.0;
    for (std::size_t p = 0; p < n.pore_count(); ++p) {
        regions += n.pore_region_volume[p];
        top += (n.pore_boundary[p] & (1u << top_wall(2))) ? 1 : 0;
        bottom += (n.pore_boundary[p] & (1u << bottom_wall(2))) ? 1 : 0;
        if (!(n.pore_boundary[p] & face_lateral))
            continue;
        ++lateral;
        // A pore on the surface is well shaped: its orthogonal sphere is small and its centre
        // inside the specimen (a flat hull sliver has a huge one, far away).
        Vec3 o_c;
        double rho2 = 0.0;
        ASSERT_TRUE(orthocentre(region(n, pk.centres, pk.radii, p), o_c, rho2));
        EXPECT_LE(rho2, std::pow(o.lateral_alpha * r_max, 2));
        EXPECT_LE(pk.specimen.radial_distance(o_c), pk.specimen.radius);
    }
    EXPECT_GT(lateral, 0u);
    EXPECT_GT(top, 0u);
    EXPECT_GT(bottom, 0u);
    // The network fills the cylinder but for a surface layer thinner than one largest diameter.
    const double h = pk.specimen.axial_max - pk.specimen.axial_min;
    EXPECT_LT(regions, pk.specimen.volume());
    EXPECT_GT(regions, pi * std::pow(pk.specimen.radius - 2 * r_max, 2) * h);
}

// A point on a platen (or the mantle) counts as inside whatever the rounding: a platen cell's
// orthocentre lies on the platen in exact arithmetic, and one computed an ulp or a few beyond it
// must not drop the cell. A point a measurable distance beyond is outside.
TEST(PnmNetwork, CylinderHoldsPointsOnItsPlatensUpToRounding) {
    Specimen s;
    s.shape = SpecimenShape::cylinder;
    s.axis = 2;
    s.centre = {0.1, -0.2};
    s.radius = 0.3;
    s.axial_min = 0.1; // not a binary fraction: coordinates near it carry rounding
    s.axial_max = 0.7;
    const double below = std::nextafter(s.axial_min, -1.0);
    const double above = std::nextafter(s.axial_max, 1.0);
    EXPECT_TRUE(s.cylinder_holds(Vec3(0.1, -0.2, s.axial_min)));
    EXPECT_TRUE(s.cylinder_holds(Vec3(0.1, -0.2, s.axial_max)));
    EXPECT_TRUE(s.cylinder_holds(Vec3(0.1, -0.2, below)));
    EXPECT_TRUE(s.cylinder_holds(Vec3(0.1, -0.2, above)));
    EXPECT_TRUE(s.cylinder_holds(Vec3(0.1, -0.2, s.axial_min - 1e-12)));
    EXPECT_TRUE(s.cylinder_holds(Vec3(0.1 + s.radius, -0.2, 0.4)));
    EXPECT_FALSE(s.cylinder_holds(Vec3(0.1, -0.2, s.axial_min - 1e-6)));
    EXPECT_FALSE(s.cylinder_holds(Vec3(0.1, -0.2, s.axial_max + 1e-6)));
    EXPECT_FALSE(s.cylinder_holds(Vec3(0.1 + s.radius + 1e-6, -0.2, 0.4)));
    EXPECT_DOUBLE_EQ(s.size(), 0.6);
}

// The network does not depend on where the specimen sits: moved along its axis by amounts that
// put every platen at a coordinate with rounding, it keeps the same pores next to each platen
// (a platen cell's orthocentre lies exactly on the platen, so a strict comparison would drop
// such cells at random), and the same pore count and region volume.
TEST(PnmNetwork, PlatenCellsSurviveAShiftOfTheSpecimen) {
    const auto& pk = cylinder_packing();
    auto platen_pores = [](const PoreNetwork& n, int wall) {
        std::size_t c = 0;
        for (std::size_t p = 0; p < n.pore_count(); ++p)
            c += (n.pore_boundary[p] & (1u << wall)) ? 1 : 0;
        return c;
    };
    const PoreNetwork ref = build_pore_network(pk.centres, pk.radii, pk.specimen);
    const std::size_t bottom = platen_pores(ref, bottom_wall(2)), top = platen_pores(ref, top_wall(2));
    ASSERT_GT(bottom, 0u);
    ASSERT_GT(top, 0u);
    double ref_volume = 0.0;
    for (double v : ref.pore_region_volume) ref_volume += v;
    const double h = pk.specimen.axial_max - pk.specimen.axial_min;
    for (double shift : {0.1 * h, 0.37 * h, 1.3 * h, 3.7 * h, 11.1 * h}) {
        std::vector<Vec3> c = pk.centres;
        for (auto& x : c) x.z() += shift;
        Specimen s = pk.specimen;
        s.axial_min += shift;
        s.axial_max += shift;
        const PoreNetwork n = build_pore_network(c, pk.radii, s);
        EXPECT_EQ(platen_pores(n, bottom_wall(2)), bottom) << "shift " << shift;
        EXPECT_EQ(platen_pores(n, top_wall(2)), top) << "shift " << shift;
        EXPECT_EQ(n.pore_count(), ref.pore_count()) << "shift " << shift;
        double volume = 0.0;
        for (double v : n.pore_region_volume) volume += v;
        EXPECT_NEAR(volume, ref_volume, 1e-9 * ref_volume) << "shift " << shift;
    }
}

TEST(PnmNetwork, BadInputIsAClearError) {
    const Specimen box = unit_box();
    const std::vector<Vec3> four{Vec3(0.2, 0.2, 0.2), Vec3(0.8, 0.2, 0.2), Vec3(0.2, 0.8, 0.2),
                                 Vec3(0.3, 0.3, 0.8)};
    EXPECT_NE(error_of(std::span(four).first(1), std::vector<double>{0.1}, box).find("at least 4"),
              std::string::npos);
    EXPECT_NE(
        error_of(std::span(four).first(3), std::vector<double>(3, 0.1), box).find("at least 4"),
        std::string::npos);
    EXPECT_NE(error_of(four, std::vector<double>{0.1, 0.0, 0.1, 0.1}, box).find("radius"),
              std::string::npos);
    EXPECT_NE(error_of(four, std::vector<double>{0.1, -0.1, 0.1, 0.1}, box).find("sphere 1"),
              std::string::npos);
    EXPECT_NE(error_of(four, std::vector<double>{0.1, 0.1}, box).find("radii"), std::string::npos);
    std::vector<Vec3> plane;
    for (int i = 0; i < 10; ++i)
        plane.emplace_back(0.1 + 0.08 * i, 0.1 + 0.05 * (i % 3), 0.5);
    EXPECT_NE(error_of(plane, std::vector<double>(10, 0.01), box).find("coplanar"),
              std::string::npos);
    std::vector<Vec3> line;
    for (int i = 0; i < 6; ++i)
        line.emplace_back(0.1 + 0.1 * i, 0.5, 0.5);
    EXPECT_NE(error_of(line, std::vector<double>(6, 0.01), box).find("collinear"),
              std::string::npos);
    std::vector<Vec3> same(5, Vec3(0.5, 0.5, 0.5));
    EXPECT_NE(error_of(same, std::vector<double>(5, 0.01), box).find("coincide"),
              std::string::npos);
    auto outside = four;
    outside[2].z() = 1.5;
    EXPECT_NE(error_of(outside, std::vector<double>(4, 0.1), box).find("outside"),
              std::string::npos);
    NetworkOptions wet;
    wet.contact_angle = 0.3;
    EXPECT_NE(error_of(four, std::vector<double>(4, 0.1), box, wet).find("MS-P"),
              std::string::npos);
    Specimen flat = box;
    flat.box_max.z() = 0.0;
    EXPECT_NE(error_of(four, std::vector<double>(4, 0.1), flat).find("empty"), std::string::npos);
}

} // namespace
} // namespace dempnm::pnm
