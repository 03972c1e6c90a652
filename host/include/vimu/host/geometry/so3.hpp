#pragma once
// The SO(3) exponential and logarithm on unit quaternions (rotation vectors in radians),
// shared by the integrators and the splines.
#include <Eigen/Geometry>

namespace vimu::host::geometry {

// exp of a rotation vector as a unit quaternion (exact, with a series near zero).
Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& rotation_rad);
// The rotation vector of a unit quaternion, angle in [0, pi] (q and -q give the same).
Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& rotation);

}  // namespace vimu::host::geometry
