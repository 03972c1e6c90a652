#include "vimu/host/geometry/so3.hpp"

#include <cmath>

namespace vimu::host::geometry {

Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& rotation) {
  const double angle = rotation.norm();
  const double half = 0.5 * angle;
  // sin(a/2)/a by its series below 1e-5 rad (relative error < 1e-21 there).
  const double scale = angle < 1e-5 ? 0.5 - angle * angle / 48.0 : std::sin(half) / angle;
  return Eigen::Quaterniond(std::cos(half), scale * rotation.x(), scale * rotation.y(), scale * rotation.z());
}

Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& rotation) {
  // The hemisphere with w >= 0 gives the angle in [0, pi].
  const double sign = rotation.w() < 0 ? -1.0 : 1.0;
  const Eigen::Vector3d v = sign * rotation.vec();
  const double w = sign * rotation.w();
  const double sin_half = v.norm();
  // angle / sin(angle/2) = 2 atan2(s, w) / s; its series 2/w (1 - s^2/(3 w^2)) near zero.
  if (sin_half < 1e-8) return (2.0 / w) * (1.0 - sin_half * sin_half / (3.0 * w * w)) * v;
  return (2.0 * std::atan2(sin_half, w) / sin_half) * v;
}

}  // namespace vimu::host::geometry
