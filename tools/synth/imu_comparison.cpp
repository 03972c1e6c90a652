#include "imu_comparison.hpp"

#include <stdexcept>
#include <vector>

#include <fmt/core.h>

namespace vimu::tools {
namespace {

namespace spline = host::spline;
namespace trajectory = host::trajectory;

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

// The spline's noise-free gyro against a real IMU (minus the ground-truth bias when the
// trajectory carries it), at the real IMU's time stamps inside both.
GyroComparison compare_gyro(const spline::PoseSpline& s, const trajectory::Trajectory& truth, const std::vector<trajectory::ImuRow>& real,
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
  if (c.samples == 0) throw std::runtime_error("--compare-imu: the IMU file has no sample inside the trajectory's time range");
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

nlohmann::ordered_json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::ordered_json comparison_json(const GyroComparison& c) {
  return {{"knot_spacing_s", c.knot_spacing_s},
          {"samples", c.samples},
          {"duration_s", c.duration_s},
          {"bias_subtracted", c.bias_subtracted},
          {"difference_rms_rad_s", vector_json(c.difference_rms)},
          {"averaged_100ms_difference_rms_rad_s", vector_json(c.averaged_difference_rms)},
          {"signal_rms_rad_s", vector_json(c.signal_rms)}};
}

void print_comparison(const GyroComparison& c) {
  fmt::print(
      "gyro vs real IMU{} (knot spacing {:.4g} s, {} samples over {:.1f} s): RMS difference x {:.5f} y {:.5f} z {:.5f} rad/s, "
      "after a 100 ms average {:.5f} {:.5f} {:.5f} (signal RMS {:.4f} {:.4f} {:.4f})\n",
      c.bias_subtracted ? " minus ground-truth bias" : " (no bias in the trajectory: not subtracted)", c.knot_spacing_s, c.samples,
      c.duration_s, c.difference_rms.x(), c.difference_rms.y(), c.difference_rms.z(), c.averaged_difference_rms.x(),
      c.averaged_difference_rms.y(), c.averaged_difference_rms.z(), c.signal_rms.x(), c.signal_rms.y(), c.signal_rms.z());
}

}  // namespace

void compare_with_real_imu(const SynthSettings& settings, const SynthMotion& motion, nlohmann::ordered_json& report) {
  if (!motion.truth) throw std::runtime_error("--compare-imu needs a trajectory file (not --course)");
  std::vector<std::string> notes;
  const std::vector<trajectory::ImuRow> real = trajectory::read_euroc_imu(settings.compare_imu, &notes);
  for (const std::string& note : notes) fmt::print(stderr, "vimu synth: {}\n", note);
  const trajectory::TimeGaps gaps = trajectory::find_time_gaps(real);
  if (gaps.count > 0) fmt::print(stderr, "vimu synth: {}: {} (the comparison skips no sample)\n", settings.compare_imu, gaps.describe());
  const GyroComparison main = compare_gyro(motion.fit->spline, *motion.truth, real, settings.knot_spacing_s);
  print_comparison(main);
  report["gyro_comparison"] = comparison_json(main);
  report["gyro_comparison"]["imu_gaps"] = gaps.count;
  if (settings.sweep_knot_spacing_s.empty()) return;
  nlohmann::ordered_json sweep = nlohmann::ordered_json::array();
  GyroComparison best;
  double best_total = 1e300;
  for (const double spacing : settings.sweep_knot_spacing_s) {
    spline::FitOptions options;
    options.knot_spacing_ns = seconds_to_ns(spacing, "--sweep-knot-spacing");
    const spline::FitResult f = spline::fit_pose_spline(motion.truth->poses, options);
    const GyroComparison c = compare_gyro(f.spline, *motion.truth, real, spacing);
    print_comparison(c);
    const double total = c.difference_rms.squaredNorm();
    if (total < best_total) {
      best_total = total;
      best = c;
    }
    sweep.push_back(comparison_json(c));
  }
  fmt::print("smallest gyro difference at knot spacing {:.4g} s\n", best.knot_spacing_s);
  report["sweep"] = sweep;
  report["best_knot_spacing_s"] = best.knot_spacing_s;
}

}  // namespace vimu::tools
