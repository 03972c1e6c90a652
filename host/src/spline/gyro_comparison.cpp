#include "vimu/host/spline/gyro_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vimu::host::spline {

bool overlaps(const PoseSpline& s, const trajectory::Trajectory& truth, const std::vector<trajectory::ImuRow>& real) {
  const std::int64_t first = std::max(s.start_ns(), truth.poses.front().time_ns);
  const std::int64_t last = std::min(s.end_ns(), truth.poses.back().time_ns);
  return std::any_of(real.begin(), real.end(), [&](const trajectory::ImuRow& row) { return row.time_ns >= first && row.time_ns <= last; });
}

// The spline's noise-free gyro against a real IMU (minus the ground-truth bias when the
// trajectory carries it), at the real IMU's time stamps inside both.
GyroComparison compare_gyro(const PoseSpline& s, const trajectory::Trajectory& truth, const std::vector<trajectory::ImuRow>& real,
                            double knot_spacing_s) {
  GyroComparison c;
  c.knot_spacing_s = knot_spacing_s;
  c.bias_subtracted = !truth.extras.empty();
  const std::int64_t first = std::max(s.start_ns(), truth.poses.front().time_ns);
  const std::int64_t last = std::min(s.end_ns(), truth.poses.back().time_ns);
  std::int64_t first_used = 0, last_used = 0;
  std::vector<Eigen::Vector3d> differences;
  for (const trajectory::ImuRow& row : real) {
    if (row.time_ns < first || row.time_ns > last) continue;
    const Eigen::Vector3d bias = trajectory::interpolate_extras(truth, row.time_ns).gyro_bias_rad_s;
    const Eigen::Vector3d measured = row.gyro_rad_s - bias;
    const Eigen::Vector3d synthesized = s.evaluate(row.time_ns).angular_velocity_rad_s;
    c.difference_rms += (measured - synthesized).cwiseAbs2();
    differences.push_back(measured - synthesized);
    c.signal_rms += measured.cwiseAbs2();
    if (c.samples == 0) first_used = row.time_ns;
    last_used = row.time_ns;
    ++c.samples;
  }
  if (c.samples == 0) throw std::runtime_error("the IMU record has no sample inside the trajectory's time range");
  c.difference_rms = (c.difference_rms / static_cast<double>(c.samples)).cwiseSqrt();
  c.signal_rms = (c.signal_rms / static_cast<double>(c.samples)).cwiseSqrt();
  c.duration_s = static_cast<double>(last_used - first_used) * 1e-9;
  const double period_s = c.samples > 1 ? c.duration_s / static_cast<double>(c.samples - 1) : 1;
  const auto half = static_cast<std::size_t>(std::llround(0.05 / period_s));
  std::size_t averaged = 0;
  Eigen::Vector3d window = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < differences.size(); ++i) {
    window += differences[i];
    if (i >= 2 * half + 1) window -= differences[i - 2 * half - 1];
    if (i >= 2 * half) {
      c.averaged_difference_rms += (window / static_cast<double>(2 * half + 1)).cwiseAbs2();
      ++averaged;
    }
  }
  if (averaged > 0) c.averaged_difference_rms = (c.averaged_difference_rms / static_cast<double>(averaged)).cwiseSqrt();
  return c;
}

}  // namespace vimu::host::spline
