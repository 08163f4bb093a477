#pragma once
// Linear contact law with Coulomb friction and an incremental shear spring, as PFC3D's linear model
// with the deformability method (Cundall & Strack 1979; Itasca PFC 7 "linear model"; model-brief §4).
// Pure functions of plain values: the engine, the walls and the tests all call the same kernel.
#include "dempnm/core/types.hpp"

#include <algorithm>
#include <cmath>

namespace dempnm::dem {

/// Particle–particle contact parameters (paper Table 1).
struct ContactParams {
    double youngs_modulus = 70e9;  ///< effective modulus E* [Pa] (deformability method)
    double stiffness_ratio = 1.5;  ///< kn/ks [-]
    double friction = 0.5;         ///< Coulomb μ [-]
};

/// Particle–wall contact parameters (paper: 1 MN/m, frictionless platens).
struct WallContactParams {
    double normal_stiffness = 1e6; ///< kn [N/m]
    double stiffness_ratio = 1.5;  ///< kn/ks [-]
    double friction = 0.0;         ///< Coulomb μ [-]
};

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
    if (new2 > 0.0 && old2 - new2 > 1e-15 * old2) fs *= std::sqrt(old2 / new2);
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

} // namespace dempnm::dem
