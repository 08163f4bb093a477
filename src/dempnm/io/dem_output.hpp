#pragma once
// Output of DEM state: ParaView files of particles, contacts and walls, and packing CSV export.
#include "dempnm/dem/system.hpp"
#include "dempnm/io/packing_csv.hpp"
#include "dempnm/io/vtk.hpp"
#include "dempnm/pnm/network.hpp"

#include <filesystem>

namespace dempnm::io {

/// Particles as VTK_VERTEX cells with point data id, radius, velocity, angular_velocity, force,
/// coordination (ParaView: Point Gaussian, scale by radius, or Glyph sphere scaled by radius);
/// with the capillary force on, also beta and capillary_force (the resultant attraction).
void write_particles_vtu(const std::filesystem::path& path, const dem::System& s);

/// Contacts in force as lines between the centres, with cell data normal_force (vector),
/// tangential_force (vector), normal_force_magnitude, overlap, sliding (0/1) of the mechanical
/// contact force; with the capillary force on, also the pairs it acts on and capillary_force.
void write_contacts_vtu(const std::filesystem::path& path, const dem::System& s);

/// Walls: each plane as a quad of size `plane_extent` centred on the particles' bounding box
/// projection, the cylinder as a strip of quads; cell data stress [Pa].
void write_walls_vtu(const std::filesystem::path& path, const dem::System& s);

/// Pores of a network as tetrahedra: vertices at the sphere centres `centres` (network vertex
/// order); a wall vertex becomes the projection of the pore's sphere centroid on that wall.
VtkMesh pore_mesh(const pnm::PoreNetwork& n, std::span<const Vec3> centres);

/// The packing in stable-id order (x, y, z, r), ready for write_packing_csv.
Packing packing_of(const dem::System& s);

/// A series of particle/contact/wall snapshots in `dir`: particles.pvd, contacts.pvd, walls.pvd,
/// with the .vtu files under dir/vtk/.
class DemSnapshotSeries {
  public:
    explicit DemSnapshotSeries(std::filesystem::path dir);
    /// Write one snapshot; `time` is what ParaView shows (physical time, or strain).
    void write(const dem::System& s, double time);
    /// A resumed run: keep the snapshots taken before `limit` (PvdSeries::resume_before); the
    /// next one continues their numbering.
    void resume_before(double limit);
    std::size_t size() const { return count_; }

  private:
    std::filesystem::path dir_;
    PvdSeries particles_, contacts_, walls_;
    std::size_t count_ = 0;
};

} // namespace dempnm::io
