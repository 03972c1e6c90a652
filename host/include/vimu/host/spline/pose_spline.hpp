#pragma once
// A uniform cumulative cubic B-spline on SO(3) x R^3 (Lovegrove, Patron-Perez, Sibley,
// "Spline Fusion", BMVC 2013, in the split form of Sommer et al., CVPR 2020): orientation
//   R(t) = R_i exp(b1(u) d1) exp(b2(u) d2) exp(b3(u) d3),  d_j = log(R_{i+j-1}^T R_{i+j}),
// position the ordinary cubic B-spline of the same knots. Why split rather than SE(3): the
// accelerometer measures the world-frame second derivative of position, which in the split
// form is a linear function of the control points (exact, and the position fit is linear
// least squares); on SE(3) position is coupled to rotation, so a turning body's path bends
// between knots in a way no real motion chose (see docs/synth.md).
//
// Segment i covers [start + i dt, start + (i+1) dt) and uses control points i..i+3, so n
// control points give n - 3 segments. Time is int64 nanoseconds; u in [0, 1] is the only
// floating-point time, so long trajectories lose no precision.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

namespace vimu::host::spline {

inline constexpr std::size_t kSplineOrder = 4;  // cubic: 4 control points per segment

struct SplineState {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();   // body to world
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();              // world
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();            // world
  Eigen::Vector3d acceleration_m_s2 = Eigen::Vector3d::Zero();       // world, p''
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // body frame
};

// The cumulative basis b1..b3 at u and its first and second derivatives in u.
struct CumulativeBasis {
  Eigen::Vector3d value, first, second;
};
CumulativeBasis cumulative_basis(double u);

class PoseSpline {
 public:
  PoseSpline() = default;
  // Throws std::invalid_argument unless there are at least 4 control points of each kind,
  // as many rotations as positions, and a positive spacing.
  PoseSpline(std::int64_t start_ns, std::int64_t knot_spacing_ns, std::vector<Eigen::Quaterniond> rotations,
             std::vector<Eigen::Vector3d> positions);

  std::int64_t start_ns() const { return start_ns_; }
  std::int64_t end_ns() const { return start_ns_ + static_cast<std::int64_t>(segments()) * knot_spacing_ns_; }
  std::int64_t knot_spacing_ns() const { return knot_spacing_ns_; }
  std::size_t control_points() const { return positions_.size(); }
  std::size_t segments() const { return positions_.size() - 3; }
  const std::vector<Eigen::Quaterniond>& rotations() const { return rotations_; }
  const std::vector<Eigen::Vector3d>& positions() const { return positions_; }

  // Everything at one time in [start_ns, end_ns] (throws std::out_of_range outside).
  SplineState evaluate(std::int64_t time_ns) const;
  Eigen::Quaterniond orientation(std::int64_t time_ns) const;
  Eigen::Vector3d position(std::int64_t time_ns) const;

  // The segment of a time and the position u in it.
  struct Segment {
    std::size_t index = 0;
    double u = 0;
  };
  Segment segment(std::int64_t time_ns) const;

 private:
  std::int64_t start_ns_ = 0;
  std::int64_t knot_spacing_ns_ = 1;
  std::vector<Eigen::Quaterniond> rotations_;
  std::vector<Eigen::Vector3d> positions_;
};

// Orientation of one segment from its four control rotations (the fit differentiates this).
Eigen::Quaterniond segment_orientation(const Eigen::Quaterniond& r0, const Eigen::Quaterniond& r1, const Eigen::Quaterniond& r2,
                                       const Eigen::Quaterniond& r3, double u);

// What an ideal IMU rigidly on the body measures: body rate and specific force
// R^T (p'' - g), g the world gravity vector (e.g. (0, 0, -9.81) for z up).
struct IdealImu {
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_m_s2 = Eigen::Vector3d::Zero();
};
IdealImu ideal_imu(const SplineState& state, const Eigen::Vector3d& gravity_m_s2);

}  // namespace vimu::host::spline
