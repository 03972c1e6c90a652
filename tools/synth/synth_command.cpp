// vimu synth: IMU data from a trajectory. A TUM or EuRoC ground-truth file is fitted with a
// cumulative cubic B-spline on SO(3) x R^3 (host/spline); its body rate and specific force,
// evaluated analytically at the IMU rate, go through the firmware core (truth feed, error
// model, 32-bit output) into a EuRoC dataset, or in real time over a link (HIL replay).
// --course uses the firmware's own course trajectory (exact derivatives) instead of a file.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "options/cli.hpp"
#include "../commands.hpp"
#include "../emulate/emulate_settings.hpp"
#include "../fixed_point_convert.hpp"
#include "../profile_option.hpp"
#include "profile/profile_choice.hpp"
#include "../progress_bar.hpp"
#include "camera_output.hpp"
#include "camera_rig.hpp"
#include "euroc_dataset.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/firmware/motion/course_trajectory.hpp"
#include "vimu/host/logging/ros2_bag.hpp"
#include "vimu/host/spline/spline_fit.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"
#include "vimu/host/units.hpp"

namespace vimu::tools {
namespace {

namespace spline = host::spline;
namespace trajectory = host::trajectory;

struct SynthSettings {
  std::string trajectory;
  std::string format = "auto";
  bool course = false;
  double duration_s = 20;  // --course only
  double knot_spacing_s = 0.05;
  double max_gap_s = 0.25;
  std::string profile{firmware::kDefaultProfileName};
  std::string profile_file;
  std::uint32_t rate_hz = 0;
  std::uint64_t seed = 1;
  bool noise_off = false;
  double gravity_m_s2 = 9.81;
  std::string output;
  double camera_rate_hz = 20;
  std::string camera_extrinsic;
  std::string camera;             // course | euroc | camchain YAML; empty: poses only
  bool features = false;
  std::string scene = "auto";  // house | room | auto (house with --course and no images, room otherwise)
  double pixel_noise_px = 0;
  bool images = false;
  double exposure_s = 0;
  double image_noise_levels = 0;
  std::string mcap;  // also a ROS 2 bag (MCAP)
  std::string link;
  bool realtime = true;
  std::string compare_imu;
  std::vector<double> sweep_knot_spacing_s;
  std::string report_json;
};

// The motion at one time: pose, velocity, and what an ideal IMU measures.
struct MotionState {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_m_s2 = Eigen::Vector3d::Zero();
};
using MotionSource = std::function<MotionState(std::int64_t time_ns)>;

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

Eigen::Isometry3d parse_extrinsic(const std::string& text) {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  if (text.empty()) return transform;
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string field = text.substr(start, comma - start);
    char* end = nullptr;
    const double value = std::strtod(field.c_str(), &end);
    if (field.empty() || *end != '\0' || !std::isfinite(value)) {
      throw std::runtime_error("--camera-extrinsic: '" + field + "' is not a number (x,y,z[,qw,qx,qy,qz])");
    }
    values.push_back(value);
    start = comma + 1;
  }
  if (values.size() != 3 && values.size() != 7) {
    throw std::runtime_error("--camera-extrinsic needs x,y,z or x,y,z,qw,qx,qy,qz (camera pose in the body frame, T_BC)");
  }
  transform.translation() = Eigen::Vector3d(values[0], values[1], values[2]);
  if (values.size() == 7) {
    const Eigen::Quaterniond q(values[3], values[4], values[5], values[6]);
    if (std::fabs(q.norm() - 1) > 1e-3) throw std::runtime_error(fmt::format("--camera-extrinsic: quaternion norm {:.6g} is not 1", q.norm()));
    transform.linear() = q.normalized().toRotationMatrix();
  }
  return transform;
}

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
GyroComparison compare_gyro(const spline::PoseSpline& s, const trajectory::Trajectory& truth,
                            const std::vector<trajectory::ImuRow>& real, double knot_spacing_s) {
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
  fmt::print("gyro vs real IMU{} (knot spacing {:.4g} s, {} samples over {:.1f} s): RMS difference x {:.5f} y {:.5f} z {:.5f} rad/s, "
             "after a 100 ms average {:.5f} {:.5f} {:.5f} (signal RMS {:.4f} {:.4f} {:.4f})\n",
             c.bias_subtracted ? " minus ground-truth bias" : " (no bias in the trajectory: not subtracted)", c.knot_spacing_s,
             c.samples, c.duration_s, c.difference_rms.x(), c.difference_rms.y(), c.difference_rms.z(),
             c.averaged_difference_rms.x(), c.averaged_difference_rms.y(), c.averaged_difference_rms.z(), c.signal_rms.x(),
             c.signal_rms.y(), c.signal_rms.z());
}

std::int64_t seconds_to_ns(double seconds, const char* option) {
  if (!(seconds > 0) || seconds > 1e6) throw std::runtime_error(fmt::format("{} must be a positive number of seconds", option));
  return static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

// The motion to sample: the course, or a spline through a trajectory file.
struct SynthMotion {
  MotionSource source;
  std::int64_t start_ns = 0, end_ns = 0;
  std::optional<trajectory::Trajectory> truth;
  std::optional<spline::FitResult> fit;
  std::string comment;
};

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
  if (settings.format == "tum") read.format = trajectory::TrajectoryFormat::Tum;
  else if (settings.format == "euroc") read.format = trajectory::TrajectoryFormat::Euroc;
  else if (settings.format != "auto") throw std::runtime_error("--format must be auto, tum or euroc");
  if (!(settings.max_gap_s > 0)) throw std::runtime_error("--max-gap must be positive");
  read.max_gap_s = settings.max_gap_s;
  motion.truth = trajectory::read_trajectory(settings.trajectory, read);
  const trajectory::TrajectoryReport& r = motion.truth->report;
  fmt::print("trajectory {} ({}): {} poses over {:.3f} s, median period {:.4f} s\n", settings.trajectory,
             trajectory::format_name(r.format), motion.truth->poses.size(), r.duration_s, r.median_period_s);
  for (const std::string& note : r.notes) fmt::print("  {}\n", note);
  spline::FitOptions options;
  options.knot_spacing_ns = seconds_to_ns(settings.knot_spacing_s, "--knot-spacing");
  {
    ProgressBar fitting("spline fit");
    options.progress = [&fitting](double fraction) { fitting.update(fraction); };
    motion.fit = spline::fit_pose_spline(motion.truth->poses, options);
  }
  const spline::FitResidual& f = motion.fit->residual;
  fmt::print("spline fit (SO(3) x R^3, knot spacing {:.3f} s, {} control points): position RMS {:.3f} mm, max {:.3f} mm; "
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
  report["fit"] = {{"knot_spacing_s", settings.knot_spacing_s}, {"control_points", motion.fit->spline.control_points()},
                   {"iterations", f.iterations},              {"position_rms_m", f.position_rms_m},
                   {"position_max_m", f.position_max_m},      {"rotation_rms_rad", f.rotation_rms_rad},
                   {"rotation_max_rad", f.rotation_max_rad}};
  return motion;
}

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

// The largest value over the axes of each noise term, for the dataset's sensor.yaml.
NoiseTruth noise_truth(const firmware::ImuConfig& config, const SynthSettings& settings) {
  NoiseTruth noise;
  if (settings.noise_off) return noise;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const firmware::AxisErrors& g = config.gyro.axes[axis];
    const firmware::AxisErrors& a = config.accel.axes[axis];
    noise.gyro_noise_density = std::max(noise.gyro_noise_density, from_q32(g.white_noise_density));
    noise.gyro_random_walk = std::max(noise.gyro_random_walk, from_q32(g.bias_random_walk_density));
    noise.accel_noise_density = std::max(noise.accel_noise_density, from_q32(a.white_noise_density));
    noise.accel_random_walk = std::max(noise.accel_random_walk, from_q32(a.bias_random_walk_density));
    noise.gyro_instability_sigma = std::max(noise.gyro_instability_sigma, from_q32(g.bias_instability[0].sigma));
    noise.gyro_instability_time_s = std::max(noise.gyro_instability_time_s, from_q32(g.bias_instability[0].correlation_time_s));
    noise.gyro_turn_on_sigma = std::max(noise.gyro_turn_on_sigma, from_q32(g.turn_on_bias_sigma));
    noise.accel_instability_sigma = std::max(noise.accel_instability_sigma, from_q32(a.bias_instability[0].sigma));
    noise.accel_instability_time_s = std::max(noise.accel_instability_time_s, from_q32(a.bias_instability[0].correlation_time_s));
    noise.accel_turn_on_sigma = std::max(noise.accel_turn_on_sigma, from_q32(a.turn_on_bias_sigma));
  }
  noise.profile_file = settings.profile_file;
  return noise;
}

firmware::TruthSample to_truth(std::int64_t time_ns, const MotionState& m) {
  firmware::TruthSample t{};
  t.time_ns = time_ns;
  for (std::size_t i = 0; i < 3; ++i) {
    t.gyro_rad_s[i] = to_q32(m.gyro_rad_s[static_cast<Eigen::Index>(i)]);
    t.specific_force_m_s2[i] = to_q32(m.specific_force_m_s2[static_cast<Eigen::Index>(i)]);
  }
  return t;
}

// What the dataset needs besides the settings.
struct DatasetRun {
  const firmware::ImuConfig& config;
  std::uint32_t rate_hz;
  std::uint64_t count;
  double world_gravity_m_s2;
  const CameraRig& rig;
  std::string profile_name;
};

// The landmarks the cameras see: the course's house, or a room around the motion.
host::camera::LandmarkWorld landmark_world(const SynthSettings& settings, const SynthMotion& motion) {
  const bool house = settings.scene == "house" || (settings.scene == "auto" && settings.course && !settings.images);
  if (house) return host::camera::house_world();
  Eigen::AlignedBox3d extent;
  double max_speed_m_s = 0;
  for (std::int64_t t = motion.start_ns;; t += 10'000'000) {
    const MotionState m = motion.source(std::min(t, motion.end_ns));
    extent.extend(m.position_m);
    max_speed_m_s = std::max(max_speed_m_s, m.velocity_m_s.norm());
    if (t >= motion.end_ns) break;
  }
  host::camera::RoomOptions options;
  options.seed = settings.seed;
  options.max_speed_m_s = max_speed_m_s;
  return host::camera::room_world(extent, options);
}

void print_dataset_summary(const SynthSettings& settings, const DatasetRun& run, const firmware::ImuEmulator& imu,
                           const nlohmann::ordered_json& report) {
  const std::uint64_t frames = report.contains("camera_frames") ? report["camera_frames"].get<std::uint64_t>() : 0;
  std::string camera = "poses only";
  if (run.rig.intrinsics) {
    camera = fmt::format("camera {}, {} camera(s)", run.rig.source, run.rig.cameras.size());
    if (settings.features) camera += fmt::format(", {} observations", report["observations"].get<std::uint64_t>());
    if (settings.images) camera += fmt::format(", {} images", report["images"].get<std::uint64_t>());
  }
  fmt::print("wrote {}/mav0: {} IMU samples at {} Hz ({:.3f} s, profile {}{}), ground truth, {} camera frames at {} Hz ({}){}\n",
             settings.output, run.count, run.rate_hz, static_cast<double>(imu.true_time_ns(run.count - 1)) * 1e-9,
             run.profile_name, settings.noise_off ? ", noise off" : "", frames, settings.camera_rate_hz, camera,
             settings.mcap.empty() ? "" : fmt::format("; {}: {} messages", settings.mcap, report["mcap_messages"].get<std::uint64_t>()));
}

// The camera side of a dataset: the world it sees, its files, its trigger, its bag topics.
// Built in place (the output points at the world).
struct CameraSession {
  std::optional<host::camera::LandmarkWorld> world;
  std::optional<CameraOutput> output;
  std::optional<CameraTrigger> trigger;
  std::vector<std::uint16_t> bag_topics;
};

Eigen::Isometry3d body_pose_at(const SynthMotion& motion, std::int64_t time_ns) {
  const MotionState m = motion.source(std::clamp(time_ns, motion.start_ns, motion.end_ns));
  Eigen::Isometry3d world_body = Eigen::Isometry3d::Identity();
  world_body.linear() = m.orientation.toRotationMatrix();
  world_body.translation() = m.position_m;
  return world_body;
}

void start_cameras(CameraSession& session, const SynthSettings& settings, const SynthMotion& motion, const DatasetRun& run,
                   const firmware::ImuEmulator& imu, const std::string& comment, host::logging::Ros2Bag* bag) {
  if (!(settings.camera_rate_hz > 0)) return;
  if (settings.features || settings.images) session.world = landmark_world(settings, motion);
  CameraOutputOptions options;
  options.rate_hz = settings.camera_rate_hz;
  options.features = settings.features;
  options.pixel_noise_px = settings.pixel_noise_px;
  options.seed = settings.seed;
  options.comment = comment;
  options.images = settings.images;
  options.exposure_s = settings.exposure_s;
  options.render.noise_sigma_levels = settings.image_noise_levels;
  if (bag != nullptr && settings.images) {
    for (const host::camera::CameraModel& m : run.rig.cameras) session.bag_topics.push_back(bag->image_topic("/" + m.name + "/image_raw", m.name));
    options.on_image = [bag, &session, &run](std::size_t camera, std::int64_t stamp_ns, std::span<const std::uint8_t> pixels) {
      const host::camera::CameraModel& m = run.rig.cameras[camera];
      bag->image(session.bag_topics[camera], stamp_ns, m.width_px, m.height_px, pixels);
    };
  }
  session.output.emplace(settings.output, run.rig, session.world ? &*session.world : nullptr, options);
  session.trigger.emplace(run.rig, motion.start_ns, motion.end_ns, settings.camera_rate_hz, static_cast<double>(run.rate_hz),
                          [&motion, &imu](std::uint64_t sample) { return motion.start_ns + imu.true_time_ns(sample); });
}

void advance_cameras(CameraSession& session, const SynthMotion& motion, std::int64_t time_ns) {
  if (!session.trigger) return;
  session.trigger->fire_until(time_ns, [&](std::int64_t trigger_ns) {
    session.output->frame(trigger_ns, [&motion](std::int64_t t) { return body_pose_at(motion, t); });
  });
}

void finish_cameras(CameraSession& session, const SynthSettings& settings, const CameraRig& rig, nlohmann::ordered_json& report) {
  if (!session.output) return;
  session.output->close();
  report["camera_frames"] = session.output->frames();
  report["camera_trigger_divider"] = session.trigger->divider();
  report["cameras"] = rig.cameras.size();
  if (session.world) report["landmarks"] = session.world->landmarks.size();
  if (settings.features) report["observations"] = session.output->observations();
  if (settings.images) report["images"] = session.output->images();
}

// The IMU, the ground truth and the cameras (triggered as the IMU time passes them), into
// the EuRoC folders and with --mcap a ROS 2 bag, in time order.
void write_dataset(const SynthSettings& settings, const SynthMotion& motion, firmware::ImuEmulator& imu, const DatasetRun& run,
                   nlohmann::ordered_json& report) {
  const std::string comment = motion.comment + fmt::format(", profile {}, seed {}{}", run.profile_name, settings.seed,
                                                           settings.noise_off ? ", noise off" : "");
  EurocDatasetWriter writer(settings.output, run.rate_hz, noise_truth(run.config, settings), comment, run.world_gravity_m_s2);
  std::optional<host::logging::Ros2Bag> bag;
  std::uint16_t imu_topic = 0, truth_topic = 0;
  if (!settings.mcap.empty()) {
    bag.emplace(settings.mcap);
    imu_topic = bag->imu_topic("/imu0", "imu0");
    truth_topic = bag->pose_topic("/ground_truth/pose", "world");
  }
  CameraSession cameras;
  start_cameras(cameras, settings, motion, run, imu, comment, bag ? &*bag : nullptr);
  ProgressBar progress("vimu synth");
  firmware::StepOutput out;
  std::uint64_t saturated = 0;
  for (std::uint64_t k = 0; k < run.count; ++k) {
    const std::int64_t t = motion.start_ns + imu.true_time_ns(k);
    const MotionState m = motion.source(t);
    const firmware::TruthSample fed = to_truth(t, m);
    imu.step(out, &fed);
    const host::ImuSampleSi si = host::to_si(out.sample, imu.info());
    if ((out.sample.status & (protocol::kStatusGyroSaturated | protocol::kStatusAccelSaturated)) != 0) ++saturated;
    const std::int64_t stamp_ns = motion.start_ns + static_cast<std::int64_t>(out.sample.sensor_time_ns);
    writer.imu(stamp_ns, si.gyro_rad_s, si.accel_m_s2);
    writer.ground_truth({t, m.position_m, m.orientation, m.velocity_m_s, from_q32(out.gyro_bias.total), from_q32(out.accel_bias.total)});
    if (bag) {
      bag->imu(imu_topic, stamp_ns, si.gyro_rad_s, si.accel_m_s2);
      bag->pose(truth_topic, t, m.position_m, m.orientation);
    }
    advance_cameras(cameras, motion, t);
    if ((k & 255U) == 0) progress.update(static_cast<double>(k) / static_cast<double>(run.count));
  }
  advance_cameras(cameras, motion, motion.end_ns);
  progress.finish();
  writer.close();
  finish_cameras(cameras, settings, run.rig, report);
  if (bag) {
    bag->close();
    report["mcap_messages"] = bag->messages();
  }
  print_dataset_summary(settings, run, imu, report);
  if (saturated > 0) fmt::print(stderr, "vimu synth: warning: {} samples saturated (the profile's range is too small)\n", saturated);
  report["samples"] = run.count;
  report["rate_hz"] = run.rate_hz;
  report["saturated"] = saturated;
}

// Real-time replay: the ideal values go through `vimu emulate`'s loop as a truth feed.
int stream_over_link(const SynthSettings& settings, const SynthMotion& motion, const firmware::ImuEmulator& imu,
                     const DatasetRun& run, const firmware::ImuConfig& profile_config) {
  char feed_path[] = "/tmp/vimu-synth-feed-XXXXXX";
  const int fd = mkstemp(feed_path);
  if (fd < 0) throw std::runtime_error("cannot create a temporary feed file in /tmp");
  close(fd);
  struct Remove {
    const char* path;
    ~Remove() { std::remove(path); }
  } remove_feed{feed_path};
  {
    CheckedFile feed(feed_path);
    feed.write(kEurocImuHeader);
    for (std::uint64_t k = 0; k < run.count; ++k) {
      const std::int64_t t = motion.start_ns + imu.true_time_ns(k);
      const MotionState m = motion.source(t);
      feed.write(euroc_imu_line(t, m.gyro_rad_s, m.specific_force_m_s2));
    }
    feed.close();
  }
  if (std::fabs(run.world_gravity_m_s2 - from_q32(profile_config.gravity_m_s2)) > 1e-9) {
    fmt::print(stderr, "vimu synth: note: this world's gravity is {:.9g} m/s^2, the profile's {:.9g}: a vimu host that "
               "integrates this stream needs --gravity {:.9g} (or --initial-state with the ground truth)\n",
               run.world_gravity_m_s2, from_q32(profile_config.gravity_m_s2), run.world_gravity_m_s2);
  }
  EmulateSettings emulate;
  emulate.link = settings.link;
  emulate.profile = settings.profile;
  emulate.profile_file = settings.profile_file;
  emulate.rate_hz = run.rate_hz;
  emulate.seed = settings.seed;
  emulate.motion = std::string("feed:") + feed_path;
  emulate.count = run.count;
  emulate.realtime = settings.realtime;
  emulate.enabled_terms = run.config.enabled_terms;
  return run_emulate(emulate);
}

int run_synth(const SynthSettings& settings) {
  const ChosenProfile chosen = choose_profile(settings.profile, settings.profile_file);
  const std::uint32_t rate_hz = settings.rate_hz > 0 ? settings.rate_hz : chosen.config.rate_hz;
  if (rate_hz > 10000) throw std::runtime_error(fmt::format("rate {} Hz is above the emulator's 10 kHz limit", rate_hz));
  if (settings.course == !settings.trajectory.empty()) throw std::runtime_error("give a trajectory file or --course (one of them)");
  if (settings.output.empty() && settings.link.empty() && settings.compare_imu.empty()) {
    throw std::runtime_error("nothing to do: give --output DIR, --link LINK or --compare-imu FILE");
  }
  if (!(settings.gravity_m_s2 > 0)) throw std::runtime_error("--gravity must be positive");
  const Eigen::Vector3d gravity(0, 0, -settings.gravity_m_s2);
  if (!settings.camera.empty() && !settings.camera_extrinsic.empty()) {
    throw std::runtime_error("--camera-extrinsic is for poses without --camera (a camera brings its own T_BC)");
  }
  const bool camera_content = settings.features || settings.images;
  if (camera_content && settings.camera.empty()) throw std::runtime_error("--features and --images need --camera (intrinsics)");
  if (camera_content && !(settings.camera_rate_hz > 0)) throw std::runtime_error("--features and --images need a --camera-rate above 0");
  if (!camera_content && settings.scene != "auto") throw std::runtime_error("--scene needs --features or --images");
  if (!settings.features && settings.pixel_noise_px > 0) throw std::runtime_error("--pixel-noise needs --features");
  if (!settings.mcap.empty() && settings.output.empty()) throw std::runtime_error("--mcap needs --output (the bag holds the dataset)");
  if (!settings.images && (settings.exposure_s > 0 || settings.image_noise_levels > 0)) {
    throw std::runtime_error("--exposure and --image-noise need --images");
  }
  const CameraRig rig = load_camera_rig(settings.camera, parse_extrinsic(settings.camera_extrinsic));
  nlohmann::ordered_json report = nlohmann::ordered_json::object();
  const SynthMotion motion = settings.course ? course_motion(settings, report) : trajectory_motion(settings, gravity, report);
  if (!settings.compare_imu.empty()) compare_with_real_imu(settings, motion, report);

  firmware::ImuConfig config = chosen.config;
  config.rate_hz = static_cast<std::uint16_t>(rate_hz);
  config.seed = settings.seed;
  config.encoding = firmware::Encoding::Serial;  // 32-bit values
  config.motion = firmware::MotionKind::Feed;
  config.enabled_terms = settings.noise_off ? firmware::kSaturation : firmware::kAllErrorTerms;
  firmware::ImuEmulator imu;
  if (const auto error = imu.configure(config); error != firmware::ConfigError::None) {
    throw std::runtime_error(std::string("bad configuration: ") + imu.error_detail());
  }
  // The samples: every IMU tick from the first pose to the last.
  std::uint64_t count = 0;
  while (motion.start_ns + imu.true_time_ns(count) <= motion.end_ns) ++count;
  // The world of the samples: the course keeps its own 9.81, a trajectory gets --gravity.
  const double world_gravity_m_s2 = settings.course ? from_q32(firmware::kCourseGravity_m_s2) : settings.gravity_m_s2;
  const DatasetRun run{config, rate_hz, count, world_gravity_m_s2, rig, chosen.name};
  if (!settings.output.empty()) write_dataset(settings, motion, imu, run, report);
  if (!settings.link.empty()) {
    const int status = stream_over_link(settings, motion, imu, run, chosen.config);
    if (status != kExitOk) return status;
  }
  if (!settings.report_json.empty()) write_whole_file(settings.report_json, report.dump(2) + "\n");
  return kExitOk;
}

}  // namespace

Command add_synth_command(cli::App& app) {
  auto settings = std::make_shared<SynthSettings>();
  cli::App* command = app.add_subcommand(
      "synth",
      "IMU data from a trajectory (TUM or EuRoC ground truth) by a spline fit, through the emulator's error model, into a "
      "EuRoC dataset or over a link in real time");
  command->add_option("trajectory", settings->trajectory, "TUM (t tx ty tz qx qy qz qw) or EuRoC ground-truth CSV");
  command->add_flag("--course", settings->course, "use the firmware's course trajectory (vio_data_simulation) instead of a file");
  add_number_option(*command, "--duration", settings->duration_s, "--course: seconds", {0.01, 86400.0})->capture_default_str();
  command->add_option("--format", settings->format, "auto | tum | euroc")->capture_default_str();
  add_number_option(*command, "--knot-spacing", settings->knot_spacing_s, "spline knot spacing in seconds", {0.001, 10.0})->capture_default_str();
  add_number_option(*command, "--max-gap", settings->max_gap_s, "refuse a trajectory with a longer gap between poses (seconds)",
                    {0.0, 3600.0})
      ->capture_default_str();
  cli::Option* profile_option =
      add_profile_option(*command, settings->profile, "device profile (noise, ranges, rate)")->capture_default_str();
  add_profile_file_option(*command, settings->profile_file, profile_option);
  add_number_option(*command, "--rate", settings->rate_hz, "IMU rate in Hz (0: the profile's)", {0U, 10000U});
  add_number_option(*command, "--seed", settings->seed, "random seed of the error model",
                    {std::uint64_t{0}, std::numeric_limits<std::uint64_t>::max()})->capture_default_str();
  command->add_flag("--noise-off", settings->noise_off, "no error terms at all (32-bit output, saturation kept)");
  add_number_option(*command, "--gravity", settings->gravity_m_s2, "gravity magnitude in m/s^2, world z up (--course has its own 9.81)",
                    {0.0, kMaxGravity_m_s2})->capture_default_str();
  command->add_option("--output", settings->output, "write a EuRoC dataset (mav0/...) into this folder");
  add_number_option(*command, "--camera-rate", settings->camera_rate_hz, "camera frames per second in mav0/camN (0: none)", {0.0, 1000.0})
      ->capture_default_str();
  command->add_option("--camera", settings->camera,
                      "the camera(s): course (640 x 640, vio_data_simulation), euroc (752 x 480 stereo) or a Kalibr camchain YAML; "
                      "without it, camera poses only");
  command->add_option("--camera-extrinsic", settings->camera_extrinsic,
                      "poses only: camera pose in the body frame T_BC: x,y,z[,qw,qx,qy,qz] (default identity)");
  command->add_flag("--features", settings->features,
                    "with --camera: the landmarks each camera sees, per frame (mav0/camN/observations.csv, keyframe/)");
  command->add_option("--scene", settings->scene,
                      "what the cameras see: room (floor, walls and ceiling around the trajectory, textured and lit), house "
                      "(the course simulator's points and lines: features only) or auto (house with --course and no --images, "
                      "room otherwise)")
      ->check(cli::IsMember({"auto", "house", "room"}))
      ->capture_default_str();
  add_number_option(*command, "--pixel-noise", settings->pixel_noise_px, "with --features: Gaussian pixel noise sigma (px)", {0.0, 100.0})
      ->capture_default_str();
  command->add_flag("--images", settings->images,
                    "with --camera: rendered 8-bit grey PNGs of the textured walls (mav0/camN/data.csv, data/<ns>.png)");
  add_number_option(*command, "--exposure", settings->exposure_s, "with --images: exposure time in s (motion blur; 0: none)", {0.0, 0.1})
      ->capture_default_str();
  add_number_option(*command, "--image-noise", settings->image_noise_levels, "with --images: Gaussian noise sigma in grey levels",
                    {0.0, 64.0})
      ->capture_default_str();
  command->add_option("--mcap", settings->mcap,
                      "with --output: also a ROS 2 bag (MCAP): /imu0 (sensor_msgs/Imu), /ground_truth/pose (PoseStamped), "
                      "/camN/image_raw (Image, with --images)");
  command->add_option("--link", settings->link, "also stream the samples over this link (as vimu emulate --link)");
  command->add_flag("--realtime,!--fast", settings->realtime, "--link: real time (default) or as fast as the link takes");
  command->add_option("--compare-imu", settings->compare_imu,
                      "EuRoC imu0 CSV of a real IMU on this trajectory: RMS of real gyro - bias - synthesized gyro");
  add_number_option(*command, "--sweep-knot-spacing", settings->sweep_knot_spacing_s,
                    "with --compare-imu: also fit these knot spacings (s) and report the best", {0.001, 10.0})
      ->delimiter(',');
  command->add_option("--report-json", settings->report_json, "write the trajectory report, fit residual and comparison as JSON");
  return {command, [settings] { return run_synth(*settings); }};
}

}  // namespace vimu::tools
