#pragma once
// The EuRoC CSV formats the tools write (imu0/data.csv, state_groundtruth_estimate0/data.csv),
// in one place, and a file whose every write is checked so that a full disk stops the run
// with the file's name.
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <fmt/core.h>

namespace vimu::tools {

inline constexpr const char* kEurocImuHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
    "a_RS_S_z [m s^-2]\n";
inline constexpr const char* kEurocStateHeader =
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], "
    "v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], "
    "b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n";

inline std::string euroc_imu_line(std::int64_t time_ns, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
  return fmt::format("{},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}\n", time_ns, w.x(), w.y(), w.z(), a.x(), a.y(), a.z());
}

struct GroundTruthRow {
  std::int64_t time_ns = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_m_s2 = Eigen::Vector3d::Zero();
};

inline std::string euroc_state_line(const GroundTruthRow& r) {
  const Eigen::Quaterniond& q = r.orientation;
  return fmt::format("{},{:.12g},{:.12g},{:.12g},{:.15g},{:.15g},{:.15g},{:.15g},{:.12g},{:.12g},{:.12g},{:.9g},{:.9g},{:.9g},"
                     "{:.9g},{:.9g},{:.9g}\n",
                     r.time_ns, r.position_m.x(), r.position_m.y(), r.position_m.z(), q.w(), q.x(), q.y(), q.z(),
                     r.velocity_m_s.x(), r.velocity_m_s.y(), r.velocity_m_s.z(), r.gyro_bias_rad_s.x(), r.gyro_bias_rad_s.y(),
                     r.gyro_bias_rad_s.z(), r.accel_bias_m_s2.x(), r.accel_bias_m_s2.y(), r.accel_bias_m_s2.z());
}

class CheckedFile {
 public:
  CheckedFile() = default;
  explicit CheckedFile(std::string path) { open(std::move(path)); }
  void open(std::string path) {
    path_ = std::move(path);
    out_.open(path_);
    if (!out_) throw std::runtime_error("cannot create " + path_);
  }
  bool is_open() const { return out_.is_open(); }
  void write(const std::string& text) {
    out_ << text;
    if (!out_) throw std::runtime_error("cannot write " + path_ + " (disk full?)");
  }
  void close() {
    out_.close();
    if (!out_) throw std::runtime_error("cannot write " + path_ + " (disk full?)");
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
};

// A whole small file at once (reports, yaml).
inline void write_whole_file(const std::string& path, const std::string& text) {
  CheckedFile file(path);
  file.write(text);
  file.close();
}

}  // namespace vimu::tools
