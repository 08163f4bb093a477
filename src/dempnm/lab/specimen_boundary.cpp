#include "dempnm/lab/specimen_boundary.hpp"

#include "dempnm/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::lab {

SpecimenBoundary SpecimenBoundary::rigid(const dem::System& s) {
    SpecimenBoundary b;
    if (s.planes.size() < 2)
        throw InputError("specimen: " + std::to_string(s.planes.size()) +
                         " plane wall(s), expected the bottom and top platens first");
    if (!s.cylinders.empty())
        b.lateral_ = LateralBoundary::mould;
    else if (s.planes.size() == 6)
        b.lateral_ = LateralBoundary::walls;
    else
        throw InputError("specimen: no mould cylinder and " + std::to_string(s.planes.size()) +
                         " plane walls, expected a mould or 6 walls");
    return b;
}

SpecimenBoundary SpecimenBoundary::flexible(coupling::Membrane& m) {
    SpecimenBoundary b;
    b.lateral_ = LateralBoundary::membrane;
    b.membrane_ = &m;
    return b;
}

double SpecimenBoundary::height(const dem::System& s) const {
    return s.planes[top].point.z() - s.planes[bottom].point.z();
}

double SpecimenBoundary::cross_section(const dem::System& s) const {
    switch (lateral_) {
    case LateralBoundary::mould:
        return pi * s.cylinders[0].radius * s.cylinders[0].radius;
    case LateralBoundary::walls:
        return (s.planes[3].point.x() - s.planes[2].point.x()) *
               (s.planes[5].point.y() - s.planes[4].point.y());
    case LateralBoundary::membrane:
        return membrane_->geometry().volume / height(s);
    }
    return 0.0;
}

double SpecimenBoundary::volume(const dem::System& s) const {
    if (lateral_ == LateralBoundary::membrane)
        return membrane_->geometry().volume;
    return cross_section(s) * height(s);
}

double SpecimenBoundary::axial_stress(const dem::System& s) const {
    return s.planes[top].stress();
}

double SpecimenBoundary::lateral_stress(const dem::System& s) const {
    switch (lateral_) {
    case LateralBoundary::mould:
        return s.cylinders[0].stress();
    case LateralBoundary::walls:
        return 0.25 * (s.planes[2].stress() + s.planes[3].stress() + s.planes[4].stress() +
                       s.planes[5].stress());
    case LateralBoundary::membrane:
        // From its forces on the particles, not the set value; net of the pore water's pull
        // on it (the pore-pressure model), as the mould's and the walls' stresses are.
        return membrane_->net_lateral_stress();
    }
    return 0.0;
}

void SpecimenBoundary::update_areas(dem::System& s) const {
    const double h = height(s);
    if (lateral_ != LateralBoundary::membrane || membrane_->facet_count() == 0) {
        s.planes[bottom].area = s.planes[top].area = cross_section(s);
    } else {
        // Each platen's own loaded area, the membrane's rim on it (Membrane::platen_area): with
        // the mean cross-section V / H for both, a dense 500-sphere specimen came to rest (UFR
        // 3e-5) with its top platen at sigma_3 and its bottom one 9 % below, the membrane's
        // axial resultant carrying the difference (docs/architecture.md).
        s.planes[bottom].area = membrane_->platen_area(0);
        s.planes[top].area = membrane_->platen_area(1);
    }
    if (lateral_ == LateralBoundary::mould) {
        s.cylinders[0].height = h;
    } else if (lateral_ == LateralBoundary::walls) {
        const double wx = s.planes[3].point.x() - s.planes[2].point.x();
        const double wy = s.planes[5].point.y() - s.planes[4].point.y();
        s.planes[2].area = s.planes[3].area = wy * h;
        s.planes[4].area = s.planes[5].area = wx * h;
    } else if (!s.cylinders.empty()) {
        s.cylinders[0].height = h;
    }
}

void SpecimenBoundary::servo(dem::System& s, double axial, double lateral,
                             double max_strain_rate) const {
    const double h = height(s);
    auto& t = s.planes[top];
    t.control = dem::WallControl::servo;
    t.servo.target_stress = axial;
    t.servo.max_speed = max_strain_rate * h;
    auto& b = s.planes[bottom];
    b.control = dem::WallControl::velocity;
    b.velocity = Vec3::Zero();
    switch (lateral_) {
    case LateralBoundary::mould: {
        auto& c = s.cylinders[0];
        c.control = dem::WallControl::servo;
        c.servo.target_stress = lateral;
        c.servo.max_speed = max_strain_rate * c.radius;
        break;
    }
    case LateralBoundary::walls:
        for (std::size_t k = 2; k < 6; ++k) {
            auto& w = s.planes[k];
            const double width = k < 4 ? s.planes[3].point.x() - s.planes[2].point.x()
                                       : s.planes[5].point.y() - s.planes[4].point.y();
            w.control = dem::WallControl::servo;
            w.servo.target_stress = lateral;
            w.servo.max_speed = max_strain_rate * 0.5 * width;
        }
        break;
    case LateralBoundary::membrane:
        // Stress control on what the membrane exerts: the lateral stress its forces give the
        // specimen (Membrane::lateral_stress, consistent with the Love–Weber stress) is a few %
        // below its pressure on a rough surface (the radius-offset model is exact for a smooth
        // cylinder: 0.973 of it on the 1,000-sphere demo specimen, whose consolidation could then
        // never meet a 2 % tolerance), so the pressure is the target over that share. The
        // pore water's pull T (pore-pressure model) is passed on through the same surface, so it
        // is scaled alike: the membrane then exerts σ3 + T, the skeleton carries σ3 + T and the
        // net stress (net_lateral_stress) is σ3. Without that gain a 300-sphere specimen at
        // 10 kPa got 0.979 T (docs/coupling.md).
        {
            const double share = std::clamp(membrane_->exerted_fraction(), 0.8, 1.25);
            membrane_->set_pressure(lateral / share);
            membrane_->set_fluid_gain(1.0 / share);
        }
        break;
    }
}

void SpecimenBoundary::after_chunk(dem::System& s) const {
    if (membrane_)
        membrane_->after_chunk();
    update_areas(s);
}

pnm::Specimen SpecimenBoundary::network_outline(const dem::System& s) const {
    pnm::Specimen sp;
    sp.axis = 2;
    sp.axial_min = s.planes[bottom].point.z();
    sp.axial_max = s.planes[top].point.z();
    if (lateral_ == LateralBoundary::walls) {
        sp.shape = pnm::SpecimenShape::box;
        sp.box_min = Vec3(s.planes[2].point.x(), s.planes[4].point.y(), sp.axial_min);
        sp.box_max = Vec3(s.planes[3].point.x(), s.planes[5].point.y(), sp.axial_max);
        return sp;
    }
    sp.shape = pnm::SpecimenShape::cylinder;
    const auto& c = s.cylinders.at(0);
    sp.centre = {c.cx, c.cy};
    if (lateral_ == LateralBoundary::mould) {
        sp.radius = c.radius;
    } else {
        double r = 0.0;
        for (std::size_t k = 0; k < s.particles.size(); ++k)
            r = std::max(r, sp.radial_distance(s.particles.position[k]) + s.particles.radius[k]);
        sp.radius = r;
    }
    return sp;
}

} // namespace dempnm::lab
