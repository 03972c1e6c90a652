#include "vimu/host/spline/pose_spline.hpp"

#include <stdexcept>
#include <string>

#include "vimu/host/geometry/so3.hpp"

namespace vimu::host::spline {

using geometry::quaternion_exp;
using geometry::quaternion_log;

CumulativeBasis cumulative_basis(double u) {
  const double u2 = u * u, u3 = u2 * u;
  CumulativeBasis b;
  b.value = Eigen::Vector3d((5 + 3 * u - 3 * u2 + u3) / 6, (1 + 3 * u + 3 * u2 - 2 * u3) / 6, u3 / 6);
  b.first = Eigen::Vector3d((3 - 6 * u + 3 * u2) / 6, (3 + 6 * u - 6 * u2) / 6, 3 * u2 / 6);
  b.second = Eigen::Vector3d((-6 + 6 * u) / 6, (6 - 12 * u) / 6, u);
  return b;
}

PoseSpline::PoseSpline(std::int64_t start_ns, std::int64_t knot_spacing_ns, std::vector<Eigen::Quaterniond> rotations,
                       std::vector<Eigen::Vector3d> positions)
    : start_ns_(start_ns), knot_spacing_ns_(knot_spacing_ns), rotations_(std::move(rotations)), positions_(std::move(positions)) {
  if (knot_spacing_ns_ <= 0) throw std::invalid_argument("spline knot spacing must be positive");
  if (rotations_.size() != positions_.size()) throw std::invalid_argument("spline needs as many rotations as positions");
  if (positions_.size() < kSplineOrder) throw std::invalid_argument("spline needs at least 4 control points");
}

PoseSpline::Segment PoseSpline::segment(std::int64_t time_ns) const {
  if (time_ns < start_ns_ || time_ns > end_ns()) {
    throw std::out_of_range("time " + std::to_string(time_ns) + " ns is outside the spline [" + std::to_string(start_ns_) + ", " +
                            std::to_string(end_ns()) + "] ns");
  }
  const std::int64_t offset = time_ns - start_ns_;
  auto index = static_cast<std::size_t>(offset / knot_spacing_ns_);
  std::int64_t within = offset % knot_spacing_ns_;
  if (index == segments()) {  // the end time itself: u = 1 of the last segment
    --index;
    within = knot_spacing_ns_;
  }
  return {index, static_cast<double>(within) / static_cast<double>(knot_spacing_ns_)};
}

Eigen::Quaterniond segment_orientation(const Eigen::Quaterniond& r0, const Eigen::Quaterniond& r1, const Eigen::Quaterniond& r2,
                                       const Eigen::Quaterniond& r3, double u) {
  const Eigen::Vector3d b = cumulative_basis(u).value;
  return r0 * quaternion_exp(b[0] * quaternion_log(r0.conjugate() * r1)) * quaternion_exp(b[1] * quaternion_log(r1.conjugate() * r2)) *
         quaternion_exp(b[2] * quaternion_log(r2.conjugate() * r3));
}

Eigen::Quaterniond PoseSpline::orientation(std::int64_t time_ns) const {
  const Segment s = segment(time_ns);
  const std::size_t i = s.index;
  return segment_orientation(rotations_[i], rotations_[i + 1], rotations_[i + 2], rotations_[i + 3], s.u).normalized();
}

Eigen::Vector3d PoseSpline::position(std::int64_t time_ns) const {
  const Segment s = segment(time_ns);
  const Eigen::Vector3d b = cumulative_basis(s.u).value;
  const std::size_t i = s.index;
  Eigen::Vector3d p = positions_[i];
  for (std::size_t j = 0; j < 3; ++j) p += b[static_cast<Eigen::Index>(j)] * (positions_[i + j + 1] - positions_[i + j]);
  return p;
}

SplineState PoseSpline::evaluate(std::int64_t time_ns) const {
  const Segment s = segment(time_ns);
  const CumulativeBasis b = cumulative_basis(s.u);
  const std::size_t i = s.index;
  const double dt = static_cast<double>(knot_spacing_ns_) * 1e-9;
  SplineState state;
  state.position_m = positions_[i];
  Eigen::Quaterniond r = rotations_[i];
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // in units of 1/u
  for (std::size_t j = 0; j < 3; ++j) {
    const auto k = static_cast<Eigen::Index>(j);
    const Eigen::Vector3d delta_p = positions_[i + j + 1] - positions_[i + j];
    state.position_m += b.value[k] * delta_p;
    state.velocity_m_s += b.first[k] * delta_p;
    state.acceleration_m_s2 += b.second[k] * delta_p;
    // R = R_i A1 A2 A3 with A_j = exp(b_j d_j): the body rate follows the product,
    // w_j = A_j^T w_{j-1} + b_j' d_j (d_j commutes with its own exponential).
    const Eigen::Vector3d d = quaternion_log(rotations_[i + j].conjugate() * rotations_[i + j + 1]);
    const Eigen::Quaterniond a = quaternion_exp(b.value[k] * d);
    r = r * a;
    omega = a.conjugate() * omega + b.first[k] * d;
  }
  state.orientation = r.normalized();
  state.velocity_m_s /= dt;
  state.acceleration_m_s2 /= dt * dt;
  state.angular_velocity_rad_s = omega / dt;
  return state;
}

IdealImu ideal_imu(const SplineState& state, const Eigen::Vector3d& gravity_m_s2) {
  IdealImu imu;
  imu.gyro_rad_s = state.angular_velocity_rad_s;
  imu.specific_force_m_s2 = state.orientation.conjugate() * (state.acceleration_m_s2 - gravity_m_s2);
  return imu;
}

}  // namespace vimu::host::spline
