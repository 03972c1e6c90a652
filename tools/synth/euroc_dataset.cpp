#include "euroc_dataset.hpp"

#include <filesystem>
#include <stdexcept>

#include <fmt/core.h>

namespace vimu::tools {
namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path + " (disk full?)");
}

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
                                       const std::string& comment)
    : body_to_camera_(body_to_camera) {
  namespace fs = std::filesystem;
  const fs::path mav = fs::path(root) / "mav0";
  std::error_code error;
  for (const char* folder : {"imu0", "state_groundtruth_estimate0", "cam0"}) {
    if (std::string(folder) == "cam0" && camera_rate_hz <= 0) continue;
    fs::create_directories(mav / folder, error);
    if (error) throw std::runtime_error("cannot create " + (mav / folder).string() + ": " + error.message());
  }
  imu_path_ = (mav / "imu0" / "data.csv").string();
  truth_path_ = (mav / "state_groundtruth_estimate0" / "data.csv").string();
  imu_.open(imu_path_);
  truth_.open(truth_path_);
  if (!imu_) throw std::runtime_error("cannot create " + imu_path_);
  if (!truth_) throw std::runtime_error("cannot create " + truth_path_);
  imu_ << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
          "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  truth_ << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
            "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
            "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n";
  write_text((mav / "imu0" / "sensor.yaml").string(),
             fmt::format("#Default imu sensor yaml file\nsensor_type: imu\ncomment: {}\n\n"
                         "# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [{}"
                         "rate_hz: {:.12g}\n\n"
                         "# The true noise of the synthesized data (Kalibr units, continuous time; 0 = that term is off)\n"
                         "gyroscope_noise_density: {:.9g}     # [ rad / s / sqrt(Hz) ]   ( gyro \"white noise\" )\n"
                         "gyroscope_random_walk: {:.9g}       # [ rad / s^2 / sqrt(Hz) ] ( gyro bias diffusion )\n"
                         "accelerometer_noise_density: {:.9g} # [ m / s^2 / sqrt(Hz) ]   ( accel \"white noise\" )\n"
                         "accelerometer_random_walk: {:.9g}   # [ m / s^3 / sqrt(Hz) ]   ( accel bias diffusion )\n",
                         comment, matrix_rows(Eigen::Isometry3d::Identity()).substr(9), imu_rate_hz, noise.gyro_noise_density,
                         noise.gyro_random_walk, noise.accel_noise_density, noise.accel_random_walk));
  if (camera_rate_hz > 0) {
    camera_path_ = (mav / "cam0" / "data_tum.txt").string();
    camera_.open(camera_path_);
    if (!camera_) throw std::runtime_error("cannot create " + camera_path_);
    camera_ << "# camera poses T_WC (TUM: t[s] tx ty tz qx qy qz qw), T_WC = T_WB T_BC\n";
    write_text((mav / "cam0" / "sensor.yaml").string(),
               fmt::format("#Camera extrinsics and rate (poses only: vimu synthesizes no images)\nsensor_type: camera\n"
                           "comment: {}\n\n# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [{}"
                           "rate_hz: {:.12g}\n",
                           comment, matrix_rows(body_to_camera).substr(9), camera_rate_hz));
  }
}

void EurocDatasetWriter::check(std::ofstream& out, const std::string& path) {
  if (!out) throw std::runtime_error("cannot write " + path + " (disk full?)");
}

void EurocDatasetWriter::imu(std::int64_t time_ns, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
  imu_ << fmt::format("{},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}\n", time_ns, w.x(), w.y(), w.z(), a.x(), a.y(), a.z());
  check(imu_, imu_path_);
}

void EurocDatasetWriter::ground_truth(const GroundTruthRow& r) {
  const Eigen::Quaterniond& q = r.orientation;
  truth_ << fmt::format("{},{:.12g},{:.12g},{:.12g},{:.15g},{:.15g},{:.15g},{:.15g},{:.12g},{:.12g},{:.12g},{:.9g},{:.9g},{:.9g},"
                        "{:.9g},{:.9g},{:.9g}\n",
                        r.time_ns, r.position_m.x(), r.position_m.y(), r.position_m.z(), q.w(), q.x(), q.y(), q.z(),
                        r.velocity_m_s.x(), r.velocity_m_s.y(), r.velocity_m_s.z(), r.gyro_bias_rad_s.x(), r.gyro_bias_rad_s.y(),
                        r.gyro_bias_rad_s.z(), r.accel_bias_m_s2.x(), r.accel_bias_m_s2.y(), r.accel_bias_m_s2.z());
  check(truth_, truth_path_);
}

void EurocDatasetWriter::camera(std::int64_t time_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (!camera_.is_open()) return;
  Eigen::Isometry3d world_body = Eigen::Isometry3d::Identity();
  world_body.linear() = q.toRotationMatrix();
  world_body.translation() = p;
  const Eigen::Isometry3d world_camera = world_body * body_to_camera_;
  const Eigen::Quaterniond qc(world_camera.linear());
  const Eigen::Vector3d& t = world_camera.translation();
  camera_ << fmt::format("{}.{:09d} {:.9g} {:.9g} {:.9g} {:.12g} {:.12g} {:.12g} {:.12g}\n", time_ns / 1000000000,
                         time_ns % 1000000000, t.x(), t.y(), t.z(), qc.x(), qc.y(), qc.z(), qc.w());
  check(camera_, camera_path_);
}

void EurocDatasetWriter::close() {
  imu_.close();
  check(imu_, imu_path_);
  truth_.close();
  check(truth_, truth_path_);
  if (camera_.is_open()) {
    camera_.close();
    check(camera_, camera_path_);
  }
}

}  // namespace vimu::tools
