#include "imu_comparison.hpp"

#include <stdexcept>
#include <vector>

#include <fmt/core.h>

#include "vimu/host/spline/gyro_comparison.hpp"

namespace vimu::tools {
namespace {

namespace spline = host::spline;
namespace trajectory = host::trajectory;
using spline::compare_gyro;
using spline::GyroComparison;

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
  if (!spline::overlaps(motion.fit->spline, *motion.truth, real)) {
    throw std::runtime_error("--compare-imu: the IMU file has no sample inside the trajectory's time range");
  }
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
