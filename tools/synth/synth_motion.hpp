#pragma once
// The motion vimu synth samples: the firmware's course (exact derivatives) or a spline fitted to
// a TUM or EuRoC trajectory (host/spline), optionally after a start at rest (still_start.hpp).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "synth_settings.hpp"
#include "vimu/host/spline/spline_fit.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"

namespace vimu::tools {

// The motion at one time: pose, velocity, and what an ideal IMU measures.
struct MotionState {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_m_s2 = Eigen::Vector3d::Zero();
};
using MotionSource = std::function<MotionState(std::int64_t time_ns)>;

// The motion to sample: the course, or a spline through a trajectory file.
struct SynthMotion {
  MotionSource source;
  std::int64_t start_ns = 0, end_ns = 0;
  std::optional<host::trajectory::Trajectory> truth;
  std::optional<host::spline::FitResult> fit;
  std::string comment;
};

// Seconds (positive, at most 1e6) as nanoseconds; throws naming the option otherwise.
std::int64_t seconds_to_ns(double seconds, const char* option);
// --course for --duration seconds; the source and the report's "source".
SynthMotion course_motion(const SynthSettings& settings, nlohmann::ordered_json& report);
// The spline fit of the trajectory file (printed and in the report); throws on a bad file.
SynthMotion trajectory_motion(const SynthSettings& settings, const Eigen::Vector3d& gravity, nlohmann::ordered_json& report);
// The motion after rest_s at its first pose and a ramp_s ramp into it (host/spline/still_start):
// the course keeps its length (the rest is part of --duration), a trajectory is longer by
// rest + ramp / 2. Nothing changes for rest_s = 0.
void start_at_rest(SynthMotion& motion, double rest_s, double ramp_s, bool keep_length, const Eigen::Vector3d& gravity,
                   nlohmann::ordered_json& report);

}  // namespace vimu::tools
