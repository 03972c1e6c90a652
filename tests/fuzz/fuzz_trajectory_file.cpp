// libFuzzer: arbitrary bytes as a TUM or EuRoC trajectory. Reading either refuses the input
// with DatasetError or returns strictly increasing, unit-quaternion poses; a spline fit on
// them (bounded to ~200 segments) either refuses or gives finite residuals.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "vimu/host/spline/spline_fit.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace trajectory = vimu::host::trajectory;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  trajectory::TrajectoryReadOptions options;
  options.min_poses = 4;
  options.max_gap_s = 1e12;
  trajectory::Trajectory t;
  try {
    t = trajectory::read_trajectory(in, "fuzz", options);
  } catch (const trajectory::DatasetError&) {
    return 0;
  }
  for (std::size_t k = 0; k < t.poses.size(); ++k) {
    if (k > 0 && t.poses[k].time_ns <= t.poses[k - 1].time_ns) __builtin_trap();
    if (!(std::fabs(t.poses[k].orientation.norm() - 1) < 1e-9)) __builtin_trap();
    if (!t.poses[k].position_m.allFinite()) __builtin_trap();
  }
  if (!t.extras.empty() && t.extras.size() != t.poses.size()) __builtin_trap();
  const std::int64_t span = t.poses.back().time_ns - t.poses.front().time_ns;
  vimu::host::spline::FitOptions fit;
  fit.knot_spacing_ns = std::max<std::int64_t>(span / 200, 1);
  fit.max_iterations = 3;
  try {
    const vimu::host::spline::FitResult result = vimu::host::spline::fit_pose_spline(t.poses, fit);
    if (!std::isfinite(result.residual.position_rms_m) && t.poses.front().position_m.norm() < 1e100) {
      // Positions up to 1e100 stay finite in the normal equations; beyond, overflow is the input's.
      __builtin_trap();
    }
  } catch (const std::invalid_argument&) {
  }
  std::istringstream imu(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto rows = trajectory::read_euroc_imu(imu, "fuzz");
    for (std::size_t k = 1; k < rows.size(); ++k) {
      if (rows[k].time_ns <= rows[k - 1].time_ns) __builtin_trap();
    }
  } catch (const trajectory::DatasetError&) {
  }
  return 0;
}
