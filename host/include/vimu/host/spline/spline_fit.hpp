#pragma once
// Least-squares fit of a PoseSpline to every pose of a trajectory (not interpolation of
// control points): position is linear least squares; orientation is Gauss-Newton
// (Levenberg-damped) on the residual log(Q_k^T R(t_k)), started from the measured
// orientation interpolated at each control point's time. Both systems are banded (a pose
// touches 4 control points) and solved with a sparse Cholesky factorization.
//
// A small second-difference penalty on the control points (positions, and rotations through
// log(R_i^T R_i+1) - log(R_i-1^T R_i)) keeps control points with little or no pose in their
// support well defined (gaps; the last control points, which reach past the last pose), so
// that they follow the smoothest curve rather than drift or leave the system singular.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/spline/pose_spline.hpp"

namespace vimu::host::spline {

struct PoseStamp {
  std::int64_t time_ns = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body to world, unit
};

struct FitOptions {
  std::int64_t knot_spacing_ns = 50000000;  // 50 ms
  int max_iterations = 15;                  // rotation Gauss-Newton
  double position_smoothing = 1e-6;         // weight of (P[i-1] - 2 P[i] + P[i+1])^2, pose weight 1
  double rotation_smoothing = 1e-6;         // weight of the rotation's second difference (rad^2)
  double rotation_damping = 1e-9;
  std::function<void(double fraction)> progress;  // optional: called as the fit advances
};

struct FitResidual {
  std::size_t poses = 0;
  double position_rms_m = 0, position_max_m = 0;
  double rotation_rms_rad = 0, rotation_max_rad = 0;
  std::int64_t position_max_time_ns = 0, rotation_max_time_ns = 0;
  int iterations = 0;  // rotation Gauss-Newton iterations used
};

struct FitResult {
  PoseSpline spline;
  FitResidual residual;
};

// Poses sorted by strictly increasing time, at least 4, spanning at least one knot
// spacing; throws std::invalid_argument otherwise. The spline starts at the first pose and
// ends at or after the last.
FitResult fit_pose_spline(const std::vector<PoseStamp>& poses, const FitOptions& options);

// Poses (sorted) at a time, linear in position and slerp in orientation, clamped to the
// first and last pose outside their range. The fit starts from it; the dataset readers use it.
PoseStamp interpolate_pose(const std::vector<PoseStamp>& poses, std::int64_t time_ns);

// The residual of a spline against poses (all of them inside the spline's time range).
FitResidual fit_residual(const PoseSpline& spline, const std::vector<PoseStamp>& poses);

}  // namespace vimu::host::spline
