#pragma once
// Writes a EuRoC-format dataset (the layout VIO front ends read):
//   mav0/imu0/data.csv, mav0/imu0/sensor.yaml (true noise in Kalibr units),
//   mav0/state_groundtruth_estimate0/data.csv (p, q wxyz, v, true gyro and accel biases),
//   mav0/cam0/data_tum.txt (camera poses T_WC = T_WB T_BC, TUM format) and its sensor.yaml.
// Every write is checked: a full disk stops the run with the file's name.
#include <cstdint>
#include <fstream>
#include <string>

#include <Eigen/Geometry>

namespace vimu::tools {

struct NoiseTruth {  // the true continuous-time densities, per sensor (largest axis)
  double gyro_noise_density = 0, gyro_random_walk = 0, accel_noise_density = 0, accel_random_walk = 0;
};

struct GroundTruthRow {
  std::int64_t time_ns = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_m_s2 = Eigen::Vector3d::Zero();
};

class EurocDatasetWriter {
 public:
  // Creates the folders; camera_rate_hz 0 writes no camera.
  EurocDatasetWriter(const std::string& root, double imu_rate_hz, const NoiseTruth& noise, double camera_rate_hz,
                     const Eigen::Isometry3d& body_to_camera, const std::string& comment);
  void imu(std::int64_t time_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2);
  void ground_truth(const GroundTruthRow& row);
  void camera(std::int64_t time_ns, const Eigen::Vector3d& body_position_m, const Eigen::Quaterniond& body_orientation);
  void close();

 private:
  void check(std::ofstream& out, const std::string& path);
  std::string imu_path_, truth_path_, camera_path_;
  std::ofstream imu_, truth_, camera_;
  Eigen::Isometry3d body_to_camera_;
};

}  // namespace vimu::tools
