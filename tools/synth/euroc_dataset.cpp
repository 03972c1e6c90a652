#include "euroc_dataset.hpp"

#include <filesystem>
#include <stdexcept>

#include <fmt/core.h>

namespace vimu::tools {
namespace {

std::string matrix_rows(const Eigen::Isometry3d& transform) {
  std::string rows;
  const Eigen::Matrix4d m = transform.matrix();
  for (int r = 0; r < 4; ++r) {
    rows += fmt::format("         {:.12g}, {:.12g}, {:.12g}, {:.12g}{}\n", m(r, 0), m(r, 1), m(r, 2), m(r, 3), r < 3 ? "," : "]");
  }
  return rows;
}

}  // namespace

EurocDatasetWriter::EurocDatasetWriter(const std::string& root, double imu_rate_hz, const NoiseTruth& noise,
                                       double camera_rate_hz, const Eigen::Isometry3d& body_to_camera,
                                       const std::string& comment, double world_gravity_m_s2)
    : body_to_camera_(body_to_camera) {
  namespace fs = std::filesystem;
  const fs::path mav = fs::path(root) / "mav0";
  std::error_code error;
  for (const char* folder : {"imu0", "state_groundtruth_estimate0", "cam0"}) {
    if (std::string(folder) == "cam0" && camera_rate_hz <= 0) continue;
    fs::create_directories(mav / folder, error);
    if (error) throw std::runtime_error("cannot create " + (mav / folder).string() + ": " + error.message());
  }
  imu_.open((mav / "imu0" / "data.csv").string());
  imu_.write(kEurocImuHeader);
  truth_.open((mav / "state_groundtruth_estimate0" / "data.csv").string());
  truth_.write(kEurocStateHeader);
  truth_.write(fmt::format("{}{:.9g}\n", host::trajectory::kGravityComment, world_gravity_m_s2));
  write_whole_file((mav / "imu0" / "sensor.yaml").string(),
             fmt::format("#Default imu sensor yaml file\nsensor_type: imu\ncomment: {}\n\n"
                         "# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [{}"
                         "rate_hz: {:.12g}\n\n"
                         "# The true noise of the synthesized data (Kalibr units, continuous time; 0 = that term is off)\n"
                         "gyroscope_noise_density: {:.9g}     # [ rad / s / sqrt(Hz) ]   ( gyro \"white noise\" )\n"
                         "gyroscope_random_walk: {:.9g}       # [ rad / s^2 / sqrt(Hz) ] ( gyro bias diffusion )\n"
                         "accelerometer_noise_density: {:.9g} # [ m / s^2 / sqrt(Hz) ]   ( accel \"white noise\" )\n"
                         "accelerometer_random_walk: {:.9g}   # [ m / s^3 / sqrt(Hz) ]   ( accel bias diffusion )\n"
                         "# Also in the data (no Kalibr key): gyro bias instability {:.9g} rad/s (Gauss-Markov, tau {:.6g} s),\n"
                         "# turn-on bias sigma {:.9g} rad/s; accel bias instability {:.9g} m/s^2 (tau {:.6g} s), turn-on\n"
                         "# bias sigma {:.9g} m/s^2. The ground truth's b_w and b_a columns are the total biases added.\n",
                         comment, matrix_rows(Eigen::Isometry3d::Identity()).substr(9), imu_rate_hz, noise.gyro_noise_density,
                         noise.gyro_random_walk, noise.accel_noise_density, noise.accel_random_walk, noise.gyro_instability_sigma,
                         noise.gyro_instability_time_s, noise.gyro_turn_on_sigma, noise.accel_instability_sigma,
                         noise.accel_instability_time_s, noise.accel_turn_on_sigma) +
                 (noise.profile_file.empty()
                      ? std::string()
                      : "# Every term of every axis (more Gauss-Markov terms, sinusoids, the output filter and LSB):\n"
                        "# vimu_profile.yaml beside this file, a copy of " + noise.profile_file + ".\n"));
  if (!noise.profile_file.empty()) {
    fs::copy_file(noise.profile_file, mav / "imu0" / "vimu_profile.yaml", fs::copy_options::overwrite_existing, error);
    if (error) throw std::runtime_error("cannot copy " + noise.profile_file + ": " + error.message());
  }
  if (camera_rate_hz > 0) {
    camera_.open((mav / "cam0" / "data_tum.txt").string());
    camera_.write("# camera poses T_WC (TUM: t[s] tx ty tz qx qy qz qw), T_WC = T_WB T_BC\n");
    write_whole_file((mav / "cam0" / "sensor.yaml").string(),
               fmt::format("#Camera extrinsics and rate (poses only: vimu synthesizes no images)\nsensor_type: camera\n"
                           "comment: {}\n\n# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [{}"
                           "rate_hz: {:.12g}\n",
                           comment, matrix_rows(body_to_camera).substr(9), camera_rate_hz));
  }
}

void EurocDatasetWriter::imu(std::int64_t time_ns, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
  imu_.write(euroc_imu_line(time_ns, w, a));
}

void EurocDatasetWriter::ground_truth(const GroundTruthRow& row) { truth_.write(euroc_state_line(row)); }

void EurocDatasetWriter::camera(std::int64_t time_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (!camera_.is_open()) return;
  Eigen::Isometry3d world_body = Eigen::Isometry3d::Identity();
  world_body.linear() = q.toRotationMatrix();
  world_body.translation() = p;
  const Eigen::Isometry3d world_camera = world_body * body_to_camera_;
  const Eigen::Quaterniond qc(world_camera.linear());
  const Eigen::Vector3d& t = world_camera.translation();
  camera_.write(fmt::format("{}.{:09d} {:.9g} {:.9g} {:.9g} {:.12g} {:.12g} {:.12g} {:.12g}\n", time_ns / 1000000000,
                            time_ns % 1000000000, t.x(), t.y(), t.z(), qc.x(), qc.y(), qc.z(), qc.w()));
}

void EurocDatasetWriter::close() {
  imu_.close();
  truth_.close();
  if (camera_.is_open()) camera_.close();
}

}  // namespace vimu::tools
