#include "vimu/host/vio/vio_files.hpp"

#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "vimu/host/camera/renderer.hpp"
#include "vimu/host/io/line_file.hpp"

namespace vimu::host::vio {
namespace {

std::string comment_lines(const std::string& text) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    out += "# " + text.substr(start, end - start) + "\n";
    start = end + 1;
  }
  return out;
}

// The four noise values under their keys (with their units and notes as comments).
void emit_noise(YAML::Emitter& out, const ImuNoise& n, const std::array<const char*, 4>& keys) {
  auto entry = [&](const char* key, const NoiseValue& v, const char* unit) {
    out << YAML::Key << key << YAML::Value << float_text(v.value, 6)
        << YAML::Comment(std::string(unit) + (v.note.empty() ? "" : "; " + v.note));
  };
  entry(keys[0], n.accel_noise_density, "m/s^2/sqrt(Hz)");
  entry(keys[1], n.accel_random_walk, "m/s^3/sqrt(Hz)");
  entry(keys[2], n.gyro_noise_density, "rad/s/sqrt(Hz)");
  entry(keys[3], n.gyro_random_walk, "rad/s^2/sqrt(Hz)");
}

void emit_matrix_rows(YAML::Emitter& out, const Eigen::MatrixXd& m) {
  out << YAML::BeginSeq;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    out << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index c = 0; c < m.cols(); ++c) out << float_text(m(r, c));
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

void emit_floats(YAML::Emitter& out, std::span<const double> values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (const double v : values) out << float_text(v);
  out << YAML::EndSeq;
}

const char* kalibr_distortion(camera::Distortion d) {
  switch (d) {
    case camera::Distortion::RadialTangential:
      return "radtan";
    case camera::Distortion::Equidistant:
      return "equidistant";
    case camera::Distortion::None:
      break;
  }
  return "none";
}

// Whether camera b sees what camera a sees: of a 9 x 9 grid of a's pixels, at 2, 5 and 20 m,
// at least 5 % land in b's image.
bool views_overlap(const camera::CameraModel& a, const camera::CameraModel& b) {
  const Eigen::Isometry3d b_from_a = b.body_to_camera.inverse() * a.body_to_camera;
  int inside = 0, total = 0;
  for (int gy = 0; gy < 9; ++gy) {
    for (int gx = 0; gx < 9; ++gx) {
      const Eigen::Vector2d pixel((gx + 0.5) / 9 * a.width_px, (gy + 0.5) / 9 * a.height_px);
      const std::optional<Eigen::Vector2d> n =
          camera::undistort(a, Eigen::Vector2d((pixel.x() - a.cx_px) / a.fx_px, (pixel.y() - a.cy_px) / a.fy_px));
      if (!n) continue;
      for (const double depth : {2.0, 5.0, 20.0}) {
        ++total;
        const std::optional<camera::Projection> p = camera::project(b, b_from_a * (depth * Eigen::Vector3d(n->x(), n->y(), 1)));
        if (p && camera::in_image(b, p->pixel)) ++inside;
      }
    }
  }
  return total > 0 && 20 * inside >= total;
}

std::vector<int> overlaps_of(std::span<const camera::CameraModel> cameras, std::size_t index) {
  std::vector<int> overlaps;
  for (std::size_t j = 0; j < cameras.size(); ++j) {
    if (j != index && views_overlap(cameras[index], cameras[j])) overlaps.push_back(static_cast<int>(j));
  }
  return overlaps;
}

void emit_intrinsics(YAML::Emitter& out, const camera::CameraModel& m) {
  out << YAML::Key << "camera_model" << YAML::Value << "pinhole";
  out << YAML::Key << "distortion_coeffs" << YAML::Value;
  if (m.distortion == camera::Distortion::None) {
    out << YAML::Flow << YAML::BeginSeq << YAML::EndSeq;  // Kalibr: 'none' takes no coefficients
  } else {
    emit_floats(out, m.coefficients);
  }
  out << YAML::Key << "distortion_model" << YAML::Value << kalibr_distortion(m.distortion);
  const std::array<double, 4> k = {m.fx_px, m.fy_px, m.cx_px, m.cy_px};
  out << YAML::Key << "intrinsics" << YAML::Value;
  emit_floats(out, k);
  out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << YAML::BeginSeq << m.width_px << m.height_px << YAML::EndSeq;
  out << YAML::Key << "rostopic" << YAML::Value << "/" + m.name + "/image_raw";
}

nlohmann::ordered_json basalt_intrinsics(const camera::CameraModel& m) {
  nlohmann::ordered_json k = {{"fx", m.fx_px}, {"fy", m.fy_px}, {"cx", m.cx_px}, {"cy", m.cy_px}};
  const std::array<double, 4>& c = m.coefficients;
  switch (m.distortion) {
    case camera::Distortion::RadialTangential:
      // OpenCV's rational model with k3..k6 = 0 is Kalibr's radtan; rpmax: the fold radius.
      k.update({{"k1", c[0]},
                {"k2", c[1]},
                {"p1", c[2]},
                {"p2", c[3]},
                {"k3", 0.0},
                {"k4", 0.0},
                {"k5", 0.0},
                {"k6", 0.0},
                {"rpmax", m.max_valid_radius}});
      return {{"camera_type", "pinhole-radtan8"}, {"intrinsics", k}};
    case camera::Distortion::Equidistant:
      k.update({{"k1", c[0]}, {"k2", c[1]}, {"k3", c[2]}, {"k4", c[3]}});
      return {{"camera_type", "kb4"}, {"intrinsics", k}};
    case camera::Distortion::None:
      break;
  }
  return {{"camera_type", "pinhole"}, {"intrinsics", k}};
}

// OpenVINS's estimator settings: the keys of its own EuRoC configuration; calibration fixed (the
// files are exact), a static initialisation over the dataset's start at rest.
constexpr std::string_view kOpenVinsEstimatorConfig = R"(%YAML:1.0
# OpenVINS estimator_config.yaml for this dataset (vimu synth): the rig and IMU noise are in the
# two chain files named at the end; the calibration is exact, so nothing is calibrated online.
verbosity: "INFO"
use_fej: true
use_imuavg: true
use_rk4int: true
use_stereo: {use_stereo}
max_cameras: {cameras}
calib_cam_extrinsics: false
calib_cam_intrinsics: false
calib_cam_timeoffset: false
max_clones: 11
max_slam: 50
max_slam_in_update: 25
max_msckf_in_update: 40
dt_slam_delay: 1
gravity_mag: {gravity}
feat_rep_msckf: "GLOBAL_3D"
feat_rep_slam: "ANCHORED_MSCKF_INVERSE_DEPTH"
feat_rep_aruco: "ANCHORED_MSCKF_INVERSE_DEPTH"
try_zupt: false
zupt_chi2_multipler: 0
zupt_max_velocity: 0.1
zupt_noise_multiplier: 10
zupt_max_disparity: 0.5
zupt_only_at_beginning: false
init_window_time: 1.5 # seconds of the start at rest it looks at
init_imu_thresh: 1.0
init_max_disparity: 10.0
init_max_features: 75
init_dyn_use: false
init_dyn_min_movement: 0
init_dyn_mle_opt_calib: false
init_dyn_mle_max_iter: 50
init_dyn_mle_max_time: 0.05
init_dyn_mle_max_threads: 2
init_dyn_num_pose: 6
init_dyn_min_deg: 10.0
init_dyn_inflation_ori: 10
init_dyn_inflation_vel: 100
init_dyn_inflation_bg: 10
init_dyn_inflation_ba: 100
init_dyn_min_rec_cond: 1e-12
init_dyn_bias_g: [0.0, 0.0, 0.0]
init_dyn_bias_a: [0.0, 0.0, 0.0]
record_timing_information: false
record_timing_filepath: "/tmp/traj_timing.txt"
save_total_state: false
filepath_est: "/tmp/ov_estimate.txt"
filepath_std: "/tmp/ov_estimate_std.txt"
filepath_gt: "/tmp/ov_groundtruth.txt"
use_klt: true
num_pts: 200
fast_threshold: 20
grid_x: 5
grid_y: 5
min_px_dist: 10
knn_ratio: 0.70
track_frequency: {track_hz}
downsample_cameras: false
num_opencv_threads: 2
histogram_method: "HISTOGRAM"
use_aruco: false
num_aruco: 1024
downsize_aruco: true
up_msckf_sigma_px: 1
up_msckf_chi2_multipler: 1
up_slam_sigma_px: 1
up_slam_chi2_multipler: 1
up_aruco_sigma_px: 1
up_aruco_chi2_multipler: 1
use_mask: false
relative_config_imu: "kalibr_imu_chain.yaml"
relative_config_imucam: "kalibr_imucam_chain.yaml"
)";

}  // namespace

std::string float_text(double value, int significant_digits) {
  std::string text = significant_digits > 0 ? fmt::format("{:.{}g}", value, significant_digits) : fmt::format("{}", value);
  if (!std::isfinite(value) || text.find('.') != std::string::npos) return text;
  const std::size_t exponent = text.find('e');
  text.insert(exponent == std::string::npos ? text.size() : exponent, ".0");
  return text;
}

std::string kalibr_imu_yaml(const ImuNoise& n) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  emit_noise(out, n, {"accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density", "gyroscope_random_walk"});
  out << YAML::Key << "rostopic" << YAML::Value << n.topic;
  out << YAML::Key << "update_rate" << YAML::Value << float_text(n.rate_hz);
  out << YAML::EndMap;
  return "# Kalibr IMU noise model (imu.yaml): continuous-time densities\n" + comment_lines(n.comment) + out.c_str() + "\n";
}

std::string vins_imu_yaml(const ImuNoise& n) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  emit_noise(out, n, {"acc_n", "acc_w", "gyr_n", "gyr_w"});
  out << YAML::EndMap;
  return "%YAML:1.0\n# VINS-Mono / VINS-Fusion IMU noise\n" + comment_lines(n.comment) + out.c_str() + "\n";
}

std::string openvins_imu_chain_yaml(const ImuNoise& n) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "imu0" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "T_i_b" << YAML::Value;
  emit_matrix_rows(out, Eigen::Matrix4d::Identity());
  emit_noise(out, n, {"accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density", "gyroscope_random_walk"});
  out << YAML::Key << "rostopic" << YAML::Value << n.topic;
  out << YAML::Key << "time_offset" << YAML::Value << float_text(0);
  out << YAML::Key << "update_rate" << YAML::Value << float_text(n.rate_hz);
  // Quoted: OpenCV's FileStorage reads a plain scalar followed by a comment as empty.
  out << YAML::Key << "model" << YAML::Value << YAML::DoubleQuoted << "kalibr"
      << YAML::Comment("no intrinsic errors modelled: Tw, Ta identity, Tg zero");
  for (const char* key : {"Tw", "R_IMUtoGYRO", "Ta", "R_IMUtoACC"}) {
    out << YAML::Key << key << YAML::Value;
    emit_matrix_rows(out, Eigen::Matrix3d::Identity());
  }
  out << YAML::Key << "Tg" << YAML::Value;
  emit_matrix_rows(out, Eigen::Matrix3d::Zero());
  out << YAML::EndMap << YAML::EndMap;
  return "%YAML:1.0\n# OpenVINS kalibr_imu_chain.yaml\n" + comment_lines(n.comment) + out.c_str() + "\n";
}

std::string kalibr_camchain_yaml(std::span<const camera::CameraModel> cameras) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const camera::CameraModel& m = cameras[i];
    out << YAML::Key << m.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "T_cam_imu" << YAML::Value;
    emit_matrix_rows(out, m.body_to_camera.inverse().matrix());
    if (i > 0) {
      out << YAML::Key << "T_cn_cnm1" << YAML::Value;
      emit_matrix_rows(out, (m.body_to_camera.inverse() * cameras[i - 1].body_to_camera).matrix());
    }
    out << YAML::Key << "cam_overlaps" << YAML::Value << YAML::Flow << overlaps_of(cameras, i);
    emit_intrinsics(out, m);
    out << YAML::Key << "timeshift_cam_imu" << YAML::Value << float_text(m.time_offset_s);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string openvins_imucam_chain_yaml(std::span<const camera::CameraModel> cameras) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const camera::CameraModel& m = cameras[i];
    out << YAML::Key << m.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "T_imu_cam" << YAML::Comment("R_CtoI, p_CinI: the camera's pose in the IMU frame") << YAML::Value;
    emit_matrix_rows(out, m.body_to_camera.matrix());
    out << YAML::Key << "cam_overlaps" << YAML::Value << YAML::Flow << overlaps_of(cameras, i);
    emit_intrinsics(out, m);
    out << YAML::Key << "timeshift_cam_imu" << YAML::Value << float_text(m.time_offset_s);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return "%YAML:1.0\n# OpenVINS kalibr_imucam_chain.yaml\n" + std::string(out.c_str()) + "\n";
}

std::string openvins_estimator_config_yaml(std::span<const camera::CameraModel> cameras, double camera_rate_hz, double gravity_m_s2) {
  return fmt::format(fmt::runtime(kOpenVinsEstimatorConfig), fmt::arg("use_stereo", cameras.size() >= 2 ? "true" : "false"),
                     fmt::arg("cameras", cameras.size()), fmt::arg("gravity", float_text(gravity_m_s2, 9)),
                     fmt::arg("track_hz", float_text(camera_rate_hz + 1)));
}

std::string basalt_calibration_json(std::span<const camera::CameraModel> cameras, const ImuNoise& n) {
  nlohmann::ordered_json extrinsics = nlohmann::ordered_json::array(), intrinsics = nlohmann::ordered_json::array();
  nlohmann::ordered_json resolution = nlohmann::ordered_json::array();
  for (const camera::CameraModel& m : cameras) {
    const Eigen::Quaterniond q(m.body_to_camera.linear());
    const Eigen::Vector3d& p = m.body_to_camera.translation();
    extrinsics.push_back({{"px", p.x()}, {"py", p.y()}, {"pz", p.z()}, {"qx", q.x()}, {"qy", q.y()}, {"qz", q.z()}, {"qw", q.w()}});
    intrinsics.push_back(basalt_intrinsics(m));
    resolution.push_back({m.width_px, m.height_px});
  }
  const double offset_s = cameras.empty() ? 0.0 : cameras.front().time_offset_s;
  nlohmann::ordered_json calibration = {{"T_imu_cam", extrinsics},
                                        {"intrinsics", intrinsics},
                                        {"resolution", resolution},
                                        {"calib_accel_bias", std::vector<double>(9, 0.0)},
                                        {"calib_gyro_bias", std::vector<double>(12, 0.0)},
                                        {"imu_update_rate", n.rate_hz},
                                        {"accel_noise_std", n.accel_noise_density_axes},
                                        {"gyro_noise_std", n.gyro_noise_density_axes},
                                        {"accel_bias_std", n.accel_random_walk_axes},
                                        {"gyro_bias_std", n.gyro_random_walk_axes},
                                        {"cam_time_offset_ns", std::llround(offset_s * 1e9)},
                                        {"vignette", nlohmann::ordered_json::array()}};
  return nlohmann::ordered_json{{"value0", calibration}}.dump(4) + "\n";
}

void write_vio_files(const std::string& root, std::span<const camera::CameraModel> cameras, const ImuNoise& noise, double camera_rate_hz,
                     double gravity_m_s2) {
  namespace fs = std::filesystem;
  io::write_whole_file((fs::path(root) / "imu.yaml").string(), kalibr_imu_yaml(noise));
  if (cameras.empty()) return;
  io::write_whole_file((fs::path(root) / "camchain.yaml").string(), kalibr_camchain_yaml(cameras));
  io::write_whole_file((fs::path(root) / "basalt_calibration.json").string(), basalt_calibration_json(cameras, noise));
  const fs::path openvins = fs::path(root) / "openvins";
  std::error_code error;
  fs::create_directories(openvins, error);
  if (error) throw std::runtime_error("cannot create " + openvins.string() + ": " + error.message());
  io::write_whole_file((openvins / "estimator_config.yaml").string(),
                       openvins_estimator_config_yaml(cameras, camera_rate_hz, gravity_m_s2));
  io::write_whole_file((openvins / "kalibr_imu_chain.yaml").string(), openvins_imu_chain_yaml(noise));
  io::write_whole_file((openvins / "kalibr_imucam_chain.yaml").string(), openvins_imucam_chain_yaml(cameras));
}

}  // namespace vimu::host::vio
