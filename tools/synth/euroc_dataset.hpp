#pragma once
// Writes a EuRoC-format dataset (the layout VIO front ends read):
//   mav0/imu0/data.csv, mav0/imu0/sensor.yaml (true noise in Kalibr units),
//   mav0/state_groundtruth_estimate0/data.csv (p, q wxyz, v, true gyro and accel biases; a
//   "# gravity_m_s2:" comment line names the world's gravity, for vimu host --initial-state),
//   mav0/cam0/data_tum.txt (camera poses T_WC = T_WB T_BC, TUM format) and its sensor.yaml.
// Every write is checked: a full disk stops the run with the file's name.
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "../euroc_format.hpp"

namespace vimu::tools {

struct NoiseTruth {  // the true continuous-time densities, per sensor (largest axis)
  double gyro_noise_density = 0, gyro_random_walk = 0, accel_noise_density = 0, accel_random_walk = 0;
  // Terms Kalibr has no key for, written as comments: the first Gauss-Markov term of bias
  // instability (sigma, correlation time) and the turn-on bias sigma.
  double gyro_instability_sigma = 0, gyro_instability_time_s = 0, gyro_turn_on_sigma = 0;
  double accel_instability_sigma = 0, accel_instability_time_s = 0, accel_turn_on_sigma = 0;
  // The device profile file the data came from, copied beside sensor.yaml (empty: a built-in profile).
  std::string profile_file;
};

class EurocDatasetWriter {
 public:
  // Creates the folders; camera_rate_hz 0 writes no camera.
  EurocDatasetWriter(const std::string& root, double imu_rate_hz, const NoiseTruth& noise, double camera_rate_hz,
                     const Eigen::Isometry3d& body_to_camera, const std::string& comment, double world_gravity_m_s2);
  void imu(std::int64_t time_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2);
  void ground_truth(const GroundTruthRow& row);
  void camera(std::int64_t time_ns, const Eigen::Vector3d& body_position_m, const Eigen::Quaterniond& body_orientation);
  void close();

 private:
  CheckedFile imu_, truth_, camera_;
  Eigen::Isometry3d body_to_camera_;
};

}  // namespace vimu::tools
