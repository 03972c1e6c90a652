#pragma once
// The ideal IMU of a known motion, for analysing the noise of a moving IMU as the residual
// measured - ideal: a trajectory file (TUM, EuRoC ground truth, or `vimu emulate --truth`'s
// EuRoC state CSV, whose "# gravity_m_s2:" line gives the world's gravity) fitted by the same
// spline `vimu synth` uses (host/spline), its body rate and specific force evaluated at each
// sample time. The body frame is the IMU frame (as in EuRoC ground truth and vimu's own files).
#include <cstdint>
#include <string>

#include "vimu/host/spline/spline_fit.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"

namespace vimu::host::motion {

struct ReferenceOptions {
  std::int64_t knot_spacing_ns = 50'000'000;  // vimu synth's default
  double gravity_m_s2 = 9.81;                  // world z up; a truth file's own value wins
  trajectory::TrajectoryReadOptions read;
};

class ReferenceImu {
 public:
  // Throws trajectory::DatasetError (or std::invalid_argument from the fit) naming the file.
  ReferenceImu(const std::string& path, const ReferenceOptions& options);

  std::int64_t start_ns() const { return start_ns_; }
  std::int64_t end_ns() const { return end_ns_; }
  bool covers(std::int64_t time_ns) const { return time_ns >= start_ns_ && time_ns <= end_ns_; }
  // gyro x y z (rad/s), specific force x y z (m/s^2) at a covered time.
  void at(std::int64_t time_ns, double out[6]) const;
  double gravity_m_s2() const { return gravity_m_s2_; }
  std::string gravity_source() const { return gravity_source_; }
  const spline::FitResidual& fit_residual() const { return residual_; }
  std::size_t poses() const { return poses_; }

 private:
  spline::PoseSpline spline_;
  spline::FitResidual residual_;
  std::int64_t start_ns_ = 0, end_ns_ = 0;
  double gravity_m_s2_ = 9.81;
  std::string gravity_source_ = "given";
  std::size_t poses_ = 0;
};

}  // namespace vimu::host::motion
