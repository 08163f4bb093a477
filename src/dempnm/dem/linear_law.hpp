#pragma once
// The linear contact law with Coulomb friction and an incremental shear spring, as PFC3D's linear
// model with the deformability method (Cundall & Strack 1979; Itasca PFC 7 "linear model";
// model-brief §4), in one place: the reference law below, the parameters of its two kinds of
// contact (particle–particle, particle–wall) and the LinearLaw value that every path asks for its
// stiffnesses and its force: the pair kernels (through PairKernelArgs::set_law), the walls, the
// critical timestep, the measures and the outputs.
#include "dempnm/core/types.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::dem {

// kn = π r_min² E* / (r1 + r2)   (PFC deformability method, model-brief §4.1)
inline double pair_normal_stiffness(double youngs_modulus, double r1, double r2) {
    const double rmin = std::min(r1, r2);
    return pi * rmin * rmin * youngs_modulus / (r1 + r2);
}

struct ContactForce {
    Vec3 force; ///< total contact force on the first body [N]
    Vec3 shear; ///< updated shear force on the first body (the spring's new state) [N]
    bool sliding;
};

/// One step of the linear law for a contact with normal `n` (unit, from the first body towards the
/// other), `overlap` > 0, `relative_velocity` = velocity of the other body's contact point minus
/// the first body's, and the stored shear force `shear_old` (on the first body).
/// The stored spring is first rotated into the current tangent plane keeping its magnitude, then
/// incremented by ks·v_t·dt, then capped at μ·Fn (Coulomb). No tension: Fn = kn·overlap ≥ 0.
inline ContactForce linear_contact_force(double kn, double ks, double mu, const Vec3& n,
                                         double overlap, const Vec3& relative_velocity, double dt,
                                         const Vec3& shear_old) {
    const double fn = kn * overlap;
    // Rotate the spring into the new tangent plane, keeping its magnitude. Between two steps the
    // normal turns by a tiny angle θ and the projection shortens the spring by θ²/2; when that is
    // within rounding (1e-15 relative) the rescaling is skipped, which saves a division and a
    // square root for the many contacts that do not turn.
    Vec3 fs = shear_old - shear_old.dot(n) * n;
    const double old2 = shear_old.squaredNorm();
    const double new2 = fs.squaredNorm();
    if (new2 > 0.0 && old2 - new2 > 1e-15 * old2)
        fs *= std::sqrt(old2 / new2);
    const Vec3 vt = relative_velocity - relative_velocity.dot(n) * n;
    fs += (ks * dt) * vt;
    const double cap = mu * fn;
    const double fs2 = fs.squaredNorm();
    bool sliding = false;
    if (fs2 > cap * cap) {
        fs *= cap / std::sqrt(fs2);
        sliding = true;
    }
    return {fs - fn * n, fs, sliding};
}

/// The law of one kind of contact once its normal stiffness kn is known: kn/ks and Coulomb μ.
struct LinearLaw {
    double stiffness_ratio = 1.5; ///< kn/ks [-]
    double friction = 0.5;        ///< Coulomb μ [-]

    /// ks/kn, the factor the pair kernels take.
    double shear_ratio() const { return 1.0 / stiffness_ratio; }
    double shear_stiffness(double kn) const { return kn / stiffness_ratio; }
    /// The Coulomb limit μ kn δ of a contact at overlap δ [N].
    double sliding_limit(double kn, double overlap) const { return friction * kn * overlap; }
    /// The stiffness of the contact's stiffest mode, for the critical timestep: kn + (1 + m r²/I)
    /// ks = kn (1 + 3.5/(kn/ks)) for a solid sphere (model-brief §4.4).
    double timestep_stiffness(double kn) const { return kn * (1.0 + 3.5 / stiffness_ratio); }
    /// One step of the law (linear_contact_force) at normal stiffness kn.
    ContactForce force(double kn, const Vec3& n, double overlap, const Vec3& relative_velocity,
                       double dt, const Vec3& shear_old) const {
        return linear_contact_force(kn, shear_stiffness(kn), friction, n, overlap,
                                    relative_velocity, dt, shear_old);
    }
};

/// Particle–particle contact parameters (paper Table 1): kn by the deformability method.
struct ContactParams {
    double youngs_modulus = 70e9; ///< effective modulus E* [Pa] (deformability method)
    double stiffness_ratio = 1.5; ///< kn/ks [-]
    double friction = 0.5;        ///< Coulomb μ [-]

    double normal_stiffness(double r1, double r2) const {
        return pair_normal_stiffness(youngs_modulus, r1, r2);
    }
    LinearLaw law() const { return {stiffness_ratio, friction}; }
};

/// Particle–wall contact parameters (paper: 1 MN/m, frictionless platens): one kn for all.
struct WallContactParams {
    double normal_stiffness = 1e6; ///< kn [N/m]
    double stiffness_ratio = 1.5;  ///< kn/ks [-]
    double friction = 0.0;         ///< Coulomb μ [-]

    LinearLaw law() const { return {stiffness_ratio, friction}; }
    /// μ = 0 (the paper's platens): the law caps the spring at zero every step, so a contact's
    /// force is the normal one alone and it has no moment.
    bool frictionless() const { return friction == 0.0; }
};

} // namespace dempnm::dem
