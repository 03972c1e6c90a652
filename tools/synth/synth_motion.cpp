#include "synth_motion.hpp"

#include <filesystem>
#include <memory>
#include <stdexcept>

#include <fmt/core.h>

#include "../fixed_point_convert.hpp"
#include "../progress_bar.hpp"
#include "vimu/firmware/motion/course_trajectory.hpp"
#include "vimu/host/spline/still_start.hpp"
#include "vimu/host/units.hpp"

namespace vimu::tools {
namespace {

namespace spline = host::spline;
namespace trajectory = host::trajectory;

MotionState from_spline(const spline::PoseSpline& s, std::int64_t time_ns, const Eigen::Vector3d& gravity) {
  const spline::SplineState state = s.evaluate(time_ns);
  const spline::IdealImu imu = spline::ideal_imu(state, gravity);
  return {state.orientation, state.position_m, state.velocity_m_s, imu.gyro_rad_s, imu.specific_force_m_s2};
}

MotionState from_course(std::int64_t time_ns) {
  const firmware::TruthSample t = firmware::CourseTrajectory{}.at(time_ns);
  return {truth_orientation(t).normalized(), from_q32(t.position_m), from_q32(t.velocity_m_s), from_q32(t.gyro_rad_s),
          from_q32(t.specific_force_m_s2)};
}

}  // namespace

std::int64_t seconds_to_ns(double seconds, const char* option) {
  if (!(seconds > 0) || seconds > 1e6) throw std::runtime_error(fmt::format("{} must be a positive number of seconds", option));
  return static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

SynthMotion course_motion(const SynthSettings& settings, nlohmann::ordered_json& report) {
  SynthMotion motion;
  motion.end_ns = seconds_to_ns(settings.duration_s, "--duration");
  motion.source = from_course;
  motion.comment = "vimu synth --course (vio_data_simulation's trajectory)";
  report["source"] = "course";
  return motion;
}

SynthMotion trajectory_motion(const SynthSettings& settings, const Eigen::Vector3d& gravity, nlohmann::ordered_json& report) {
  SynthMotion motion;
  trajectory::TrajectoryReadOptions read;
  if (settings.format == "tum")
    read.format = trajectory::TrajectoryFormat::Tum;
  else if (settings.format == "euroc")
    read.format = trajectory::TrajectoryFormat::Euroc;
  else if (settings.format != "auto")
    throw std::runtime_error("--format must be auto, tum or euroc");
  if (!(settings.max_gap_s > 0)) throw std::runtime_error("--max-gap must be positive");
  read.max_gap_s = settings.max_gap_s;
  motion.truth = trajectory::read_trajectory(settings.trajectory, read);
  const trajectory::TrajectoryReport& r = motion.truth->report;
  fmt::print("trajectory {} ({}): {} poses over {:.3f} s, median period {:.4f} s\n", settings.trajectory, trajectory::format_name(r.format),
             motion.truth->poses.size(), r.duration_s, r.median_period_s);
  for (const std::string& note : r.notes) fmt::print("  {}\n", note);
  spline::FitOptions options;
  options.knot_spacing_ns = seconds_to_ns(settings.knot_spacing_s, "--knot-spacing");
  {
    ProgressBar fitting("spline fit");
    options.progress = [&fitting](double fraction) { fitting.update(fraction); };
    motion.fit = spline::fit_pose_spline(motion.truth->poses, options);
  }
  const spline::FitResidual& f = motion.fit->residual;
  fmt::print(
      "spline fit (SO(3) x R^3, knot spacing {:.3f} s, {} control points): position RMS {:.3f} mm, max {:.3f} mm; "
      "rotation RMS {:.4f} deg, max {:.4f} deg\n",
      settings.knot_spacing_s, motion.fit->spline.control_points(), f.position_rms_m * 1e3, f.position_max_m * 1e3,
      f.rotation_rms_rad * 180 / host::kPi, f.rotation_max_rad * 180 / host::kPi);
  motion.start_ns = motion.truth->poses.front().time_ns;
  motion.end_ns = motion.truth->poses.back().time_ns;
  const spline::PoseSpline* curve = &motion.fit->spline;
  motion.source = [curve, gravity](std::int64_t t) { return from_spline(*curve, t, gravity); };
  motion.comment = fmt::format("vimu synth from {} (spline knot spacing {} s)",
                               std::filesystem::path(settings.trajectory).filename().string(), settings.knot_spacing_s);
  report["source"] = settings.trajectory;
  report["format"] = trajectory::format_name(r.format);
  report["poses"] = motion.truth->poses.size();
  report["rows"] = r.rows;
  report["duration_s"] = r.duration_s;
  report["duplicates_dropped"] = r.duplicates_dropped;
  report["out_of_order"] = r.out_of_order;
  report["held_poses"] = r.held_poses;
  report["gaps"] = r.gaps;
  report["longest_gap_s"] = r.longest_gap_s;
  report["torn_lines"] = r.torn_lines;
  report["notes"] = r.notes;
  report["fit"] = {{"knot_spacing_s", settings.knot_spacing_s},
                   {"control_points", motion.fit->spline.control_points()},
                   {"iterations", f.iterations},
                   {"position_rms_m", f.position_rms_m},
                   {"position_max_m", f.position_max_m},
                   {"rotation_rms_rad", f.rotation_rms_rad},
                   {"rotation_max_rad", f.rotation_max_rad}};
  return motion;
}

void start_at_rest(SynthMotion& motion, double rest_s, double ramp_s, bool keep_length, const Eigen::Vector3d& gravity,
                   nlohmann::ordered_json& report) {
  if (!(rest_s > 0)) return;
  auto warp = std::make_shared<const spline::StillStart>(motion.start_ns, rest_s, ramp_s);
  if (!keep_length) motion.end_ns += warp->added_ns();
  MotionSource moving = std::move(motion.source);
  motion.source = [warp, moving, gravity](std::int64_t t) {
    const MotionState m = moving(warp->motion_time_ns(t));
    spline::SplineState state;
    state.orientation = m.orientation;
    state.position_m = m.position_m;
    state.velocity_m_s = m.velocity_m_s;
    state.acceleration_m_s2 = m.orientation * m.specific_force_m_s2 + gravity;
    state.angular_velocity_rad_s = m.gyro_rad_s;
    const spline::SplineState warped = warp->warp(t, state);
    const spline::IdealImu imu = spline::ideal_imu(warped, gravity);
    return MotionState{warped.orientation, warped.position_m, warped.velocity_m_s, imu.gyro_rad_s, imu.specific_force_m_s2};
  };
  motion.comment += fmt::format(", at rest for {} s then a {} s ramp into the motion", rest_s, ramp_s);
  report["still_start_s"] = rest_s;
  report["ramp_s"] = ramp_s;
}

}  // namespace vimu::tools
