#pragma once
// Basic value types shared by every layer. SI units everywhere (m, N, Pa, kg, s).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace dempnm {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Index of a particle inside a ParticleStore (its position in the arrays, not its stable id).
using Index = std::int32_t;

inline constexpr double pi = 3.14159265358979323846;

} // namespace dempnm
