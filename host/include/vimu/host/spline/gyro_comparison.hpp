#pragma once
// A pose spline's noise-free gyro against a real IMU on the same trajectory (vimu synth
// --compare-imu): how closely a spline through a motion-capture trajectory reproduces what
// the vehicle's own gyro measured.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "vimu/host/spline/pose_spline.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"

namespace vimu::host::spline {

struct GyroComparison {
  double knot_spacing_s = 0;
  std::size_t samples = 0;
  double duration_s = 0;
  Eigen::Vector3d difference_rms = Eigen::Vector3d::Zero();  // rad/s
  Eigen::Vector3d signal_rms = Eigen::Vector3d::Zero();      // the real gyro minus bias
  // The difference after a centred 100 ms moving average: what remains below ~10 Hz, where
  // the mocap sees the motion (a real airframe's vibration lies above it).
  Eigen::Vector3d averaged_difference_rms = Eigen::Vector3d::Zero();
  bool bias_subtracted = false;
};

// Whether any of `real`'s samples lies inside both the spline and the trajectory.
bool overlaps(const PoseSpline& s, const trajectory::Trajectory& truth, const std::vector<trajectory::ImuRow>& real);

// The spline's noise-free gyro against a real IMU (minus the ground-truth bias when the
// trajectory carries it), at the real IMU's time stamps inside both. Throws
// std::runtime_error when none is inside (overlaps). Cost: one spline evaluation per sample.
GyroComparison compare_gyro(const PoseSpline& s, const trajectory::Trajectory& truth, const std::vector<trajectory::ImuRow>& real,
                            double knot_spacing_s);

}  // namespace vimu::host::spline
