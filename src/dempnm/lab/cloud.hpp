#pragma once
// A loose, non-overlapping cloud of spheres in a cylindrical mould or a cuboid box, by random
// sequential addition (largest first) with a cell grid for the overlap test. The region's height
// grows when a sphere cannot be placed, so any particle count fits.
#include "dempnm/core/rng.hpp"
#include "dempnm/core/types.hpp"

#include <vector>

namespace dempnm::lab {

struct CloudRegion {
    bool cylinder = true;
    // cylinder: axis along z through (0, 0), radius; box: [-half_x, half_x] × [-half_y, half_y]
    double radius = 0.0;
    double half_x = 0.0, half_y = 0.0;
    double z_min = 0.0; ///< bottom
    double height = 0.0; ///< initial height; grows if needed
};

struct Cloud {
    std::vector<Vec3> centres;
    std::vector<double> radii;
    double height = 0.0; ///< final height of the region used
};

/// Place spheres of the given radii (any order; placed largest first, returned in input order).
Cloud generate_cloud(const std::vector<double>& radii, CloudRegion region, Rng& rng);

} // namespace dempnm::lab
