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
#include "vimu/host/io/output_folder.hpp"
#include "../progress_bar.hpp"
#include "../euroc_format.hpp"
#include "vimu/host/dataset/euroc_dataset.hpp"
#include "imu_comparison.hpp"
#include "synth_cameras.hpp"
#include "synth_motion.hpp"
#include "vimu/host/logging/dataset_bag.hpp"
#include "synth_settings.hpp"
#include "../vio/vio_folder.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/firmware/motion/course_trajectory.hpp"
#include "vimu/host/logging/ros2_bag.hpp"
#include "vimu/host/units.hpp"

namespace vimu::tools {
namespace {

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
    if (std::fabs(q.norm() - 1) > 1e-3)
      throw std::runtime_error(fmt::format("--camera-extrinsic: quaternion norm {:.6g} is not 1", q.norm()));
    transform.linear() = q.normalized().toRotationMatrix();
  }
  return transform;
}

// The largest value over the axes of each noise term, for the dataset's sensor.yaml.
host::dataset::NoiseTruth noise_truth(const firmware::ImuConfig& config, const SynthSettings& settings) {
  host::dataset::NoiseTruth noise;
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

void print_dataset_summary(const SynthSettings& settings, const DatasetRun& run, const firmware::ImuEmulator& imu,
                           const nlohmann::ordered_json& report) {
  const std::uint64_t frames = report.contains("camera_frames") ? report["camera_frames"].get<std::uint64_t>() : 0;
  std::string camera = "poses only";
  if (run.rig.intrinsics) {
    camera = fmt::format("camera {}, {} camera(s)", run.rig.source, run.rig.cameras.size());
    if (settings.features) camera += fmt::format(", {} observations", report["observations"].get<std::uint64_t>());
    if (settings.images) {
      std::uint64_t blank = 0;
      for (const auto& [name, count] : report["blank_images"].items()) blank += count.get<std::uint64_t>();
      camera += fmt::format(", {} images, {} nearly blank", report["images"].get<std::uint64_t>(), blank);
    }
  }
  fmt::print(
      "wrote {}/mav0: {} IMU samples at {} Hz ({:.3f} s, profile {}{}), ground truth, {} camera frames at {} Hz ({}){}\n", settings.output,
      run.count, run.rate_hz, static_cast<double>(imu.true_time_ns(run.count - 1)) * 1e-9, run.profile_name,
      settings.noise_off ? ", noise off" : "", frames, settings.camera_rate_hz, camera,
      settings.bag.wanted() ? fmt::format("; {}: {} messages", bag_path(settings.bag), report["mcap_messages"].get<std::uint64_t>()) : "");
}

// The IMU, the ground truth and the cameras (triggered as the IMU time passes them), into
// the EuRoC folders and with --mcap or --rosbag2 a ROS 2 bag, in time order.
void write_dataset(const SynthSettings& settings, const SynthMotion& motion, firmware::ImuEmulator& imu, const DatasetRun& run,
                   nlohmann::ordered_json& report) {
  const std::string comment =
      motion.comment + fmt::format(", profile {}, seed {}{}", run.profile_name, settings.seed, settings.noise_off ? ", noise off" : "");
  host::dataset::EurocDatasetWriter writer(settings.output, run.rate_hz, noise_truth(run.config, settings), comment,
                                           run.world_gravity_m_s2);
  host::vio::ImuNoise noise = profile_noise(run.config, settings.noise_off);
  noise.comment = comment;
  const std::span<const host::camera::CameraModel> rig =
      run.rig.intrinsics ? std::span<const host::camera::CameraModel>(run.rig.cameras) : std::span<const host::camera::CameraModel>();
  write_vio_files(settings.output, rig, noise, settings.camera_rate_hz, run.world_gravity_m_s2);
  host::logging::DatasetBag bag(settings.bag, noise, rig, motion.start_ns);
  CameraSession cameras;
  start_cameras(cameras, settings, motion, run, imu, comment, bag.bag());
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
    bag.sample(stamp_ns, si.gyro_rad_s, si.accel_m_s2, t, m.position_m, m.orientation);
    advance_cameras(cameras, motion, t);
    if ((k & 255U) == 0) progress.update(static_cast<double>(k) / static_cast<double>(run.count));
  }
  advance_cameras(cameras, motion, motion.end_ns);
  progress.finish();
  writer.close();
  finish_cameras(cameras, settings, run.rig, report);
  bag.finish();
  if (bag.bag() != nullptr) {
    report["mcap_messages"] = bag.bag()->messages();
    report["mcap_compression"] = settings.bag.compression;
  }
  print_dataset_summary(settings, run, imu, report);
  if (saturated > 0) fmt::print(stderr, "vimu synth: warning: {} samples saturated (the profile's range is too small)\n", saturated);
  report["samples"] = run.count;
  report["rate_hz"] = run.rate_hz;
  report["saturated"] = saturated;
}

// Real-time replay: the ideal values go through `vimu emulate`'s loop as a truth feed.
int stream_over_link(const SynthSettings& settings, const SynthMotion& motion, const firmware::ImuEmulator& imu, const DatasetRun& run,
                     const firmware::ImuConfig& profile_config) {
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
    fmt::print(stderr,
               "vimu synth: note: this world's gravity is {:.9g} m/s^2, the profile's {:.9g}: a vimu host that "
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
  if (settings.bag.wanted() && settings.output.empty())
    throw std::runtime_error("--mcap and --rosbag2 need --output (the bag holds the dataset)");
  if (!settings.images && (settings.exposure_s > 0 || settings.image_noise_levels > 0)) {
    throw std::runtime_error("--exposure and --image-noise need --images");
  }
  if (!settings.output.empty()) {
    host::io::prepare_output_folder("--output", settings.output, "mav0",
                                    {{"the trajectory", settings.trajectory},
                                     {"--camera", settings.camera},
                                     {"--compare-imu", settings.compare_imu},
                                     {"--profile-file", settings.profile_file}},
                                    settings.force);
  }
  const host::dataset::CameraRig rig = host::dataset::load_camera_rig(settings.camera, parse_extrinsic(settings.camera_extrinsic));
  nlohmann::ordered_json report = nlohmann::ordered_json::object();
  SynthMotion motion = settings.course ? course_motion(settings, report) : trajectory_motion(settings, gravity, report);
  if (!settings.compare_imu.empty()) compare_with_real_imu(settings, motion, report);
  // The world of the samples: the course keeps its own 9.81, a trajectory gets --gravity.
  const double world_gravity_m_s2 = settings.course ? from_q32(firmware::kCourseGravity_m_s2) : settings.gravity_m_s2;
  start_at_rest(motion, still_start_seconds(settings), settings.ramp_s, settings.course, Eigen::Vector3d(0, 0, -world_gravity_m_s2),
                report);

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
  add_number_option(*command, "--still-start", settings->still_start_s,
                    "seconds at rest at the first pose before the motion, then a smooth ramp into it (what a VIO initialises "
                    "on; part of --duration for --course, added to a trajectory; default: 2 with --camera, else 0)",
                    {0.0, 3600.0});
  add_number_option(*command, "--ramp", settings->ramp_s, "with --still-start: seconds of the ramp from rest to the motion's pace",
                    {0.01, 3600.0})
      ->capture_default_str();
  add_number_option(*command, "--knot-spacing", settings->knot_spacing_s, "spline knot spacing in seconds", {0.001, 10.0})
      ->capture_default_str();
  add_number_option(*command, "--max-gap", settings->max_gap_s, "refuse a trajectory with a longer gap between poses (seconds)",
                    {0.0, 3600.0})
      ->capture_default_str();
  cli::Option* profile_option =
      add_profile_option(*command, settings->profile, "device profile (noise, ranges, rate)")->capture_default_str();
  add_profile_file_option(*command, settings->profile_file, profile_option);
  add_number_option(*command, "--rate", settings->rate_hz, "IMU rate in Hz (0: the profile's)", {0U, 10000U});
  add_number_option(*command, "--seed", settings->seed, "random seed of the error model",
                    {std::uint64_t{0}, std::numeric_limits<std::uint64_t>::max()})
      ->capture_default_str();
  command->add_flag("--noise-off", settings->noise_off, "no error terms at all (32-bit output, saturation kept)");
  add_number_option(*command, "--gravity", settings->gravity_m_s2, "gravity magnitude in m/s^2, world z up (--course has its own 9.81)",
                    {0.0, kMaxGravity_m_s2})
      ->capture_default_str();
  command->add_option("--output", settings->output, "write a EuRoC dataset (mav0/...) into this folder (new or empty)");
  command->add_flag("--force", settings->force, "replace the dataset an earlier run wrote in --output (refused otherwise: runs never mix)");
  add_number_option(*command, "--camera-rate", settings->camera_rate_hz, "camera frames per second in mav0/camN (0: none)", {0.0, 1000.0})
      ->capture_default_str();
  command->add_option("--camera", settings->camera,
                      "the camera(s): course (640 x 640, vio_data_simulation), euroc (752 x 480 stereo) or a Kalibr camchain YAML; "
                      "without it, camera poses only");
  command->add_option("--camera-extrinsic", settings->camera_extrinsic,
                      "poses only: camera pose in the body frame T_BC: x,y,z[,qw,qx,qy,qz] (default identity)");
  command->add_flag("--features", settings->features,
                    "with --camera: the landmarks each camera sees, per frame (mav0/camN/observations.csv, keyframe/)");
  command
      ->add_option("--scene", settings->scene,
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
  add_bag_options(*command, settings->bag,
                  "with --output: /imu0 (sensor_msgs/Imu, the profile's noise as covariances), /ground_truth/pose (PoseStamped), "
                  "/tf_static (the cameras on the IMU), /camN/image_raw (Image, with --images)");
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
