#pragma once
// A dense random sphere packing for SWRC tests and the pore-network benchmark, without the DEM
// engine: diameters uniform by number in [d_min, d_max] (the paper's 11.7–34.5 µm by default),
// random positions in a cube (or a cylinder with H = D) sized for the target porosity, then
// overlap removal (Gauss–Seidel sweeps pushing overlapping pairs apart, mass-weighted, walls
// enforced) while the radii grow in stages to their final size. This is a frictionless,
// geometric packing: it has the porosity and grading asked for but not a DEM packing's contact
// network (its spheres mostly do not touch). Deterministic for a given seed.
#include "dempnm/core/types.hpp"
#include "dempnm/pnm/network.hpp"

#include <cstdint>
#include <vector>

namespace dempnm::lab {

struct TestPackingOptions {
    std::size_t count = 2000;
    double d_min = 11.7e-6;  ///< [m]
    double d_max = 34.5e-6;  ///< [m]
    double porosity = 0.394; ///< target n = e/(1+e); 0.394 is e = 0.65
    bool cylinder = false;   ///< cube (false) or cylinder with height = diameter, axis z
    std::uint64_t seed = 1;
    int growth_stages = 20;    ///< radii grow from 70 % to 100 % in this many stages
    int sweeps_per_stage = 40; ///< overlap-removal sweeps per stage (more in the last)
};

struct TestPacking {
    std::vector<Vec3> centres;
    std::vector<double> radii;
    pnm::Specimen specimen;   ///< the cube or cylinder (walls at the spheres' limits)
    double max_overlap = 0.0; ///< largest remaining overlap / smaller radius
    double porosity = 0.0;    ///< 1 − Σ V_sphere / V_specimen
};

/// Throws InputError for fewer than 4 spheres, d_min > d_max, or porosity outside [0.3, 0.9].
TestPacking generate_test_packing(const TestPackingOptions& options);

} // namespace dempnm::lab
