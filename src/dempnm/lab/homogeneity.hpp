#pragma once
// Homogeneity of a prepared specimen (issue 8): void ratio in horizontal slabs and in radial
// rings of the core (the specimen less a boundary layer of one largest diameter at every wall,
// where the walls order the spheres), and the anisotropy of the contact normals. Solid volumes
// are cut exactly at the slab planes and (to ~1e-7) at the ring cylinders (dem/measure.hpp), so
// the figures hold no binning error: what differs between slabs is the packing.
#include "dempnm/dem/system.hpp"

#include <cstddef>
#include <vector>

namespace dempnm::lab {

struct Homogeneity {
    double boundary_layer = 0;  ///< excluded at every wall [m] (one largest diameter)
    double core_void_ratio = 0; ///< of the whole core
    std::vector<double> slab_bottom, slab_top, slab_void_ratio;  ///< z range [m], e
    std::vector<double> ring_inner, ring_outer, ring_void_ratio; ///< radii [m], e (cylinder only)
    /// Solid volume of each slab / ring in units of the mean sphere volume: the equivalent
    /// number of spheres, the N of its statistical fluctuation.
    std::vector<double> slab_spheres, ring_spheres;
    double max_slab_deviation = 0; ///< max |e_slab − e_core|
    double max_ring_deviation = 0; ///< max |e_ring − e_core| (0 without rings)
    Mat3 fabric = Mat3::Zero();    ///< contact-normal fabric tensor, tr = 1
    std::size_t fabric_contacts = 0;
    /// sqrt(3/2 F':F') of the deviator F' = F − I/3: 0 for isotropic normals, 1 for all normals
    /// along one axis. Random isotropic normals give ≈ 1/sqrt(N_c) (`fabric_noise`).
    double fabric_anisotropy = 0;
    double fabric_noise = 0;
    double fabric_vertical_excess = 0; ///< F_zz − (F_xx + F_yy)/2 (> 0: more vertical normals)
};

/// Measure `s` (a cylinder mould s.cylinders[0] or a box of side walls planes[2..5], platens
/// planes[0] bottom and planes[1] top). `slabs` / `rings` ≤ 0 choose them so that each slab is
/// about two largest diameters thick and the outer ring (equal areas) at least about 1.25 wide;
/// at least 2 of each.
Homogeneity measure_homogeneity(const dem::System& s, int slabs = 0, int rings = 0);

} // namespace dempnm::lab
