#pragma once
// Writes a EuRoC-format dataset (the layout VIO front ends read):
//   mav0/imu0/data.csv, mav0/imu0/sensor.yaml (true noise in Kalibr units),
//   mav0/state_groundtruth_estimate0/data.csv (p, q wxyz, v, true gyro and accel biases; a
//   "# gravity_m_s2:" comment line names the world's gravity, for vimu host --initial-state).
// The cameras are camera_output.hpp's.
// Every write is checked: a full disk stops the run with the file's name.
#include <cstdint>
#include <string>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <yaml-cpp/emitter.h>

#include "vimu/host/io/line_file.hpp"
#include "vimu/host/trajectory/euroc_format.hpp"

namespace vimu::host::dataset {

struct NoiseTruth {  // the true continuous-time densities, per sensor (largest axis)
  double gyro_noise_density = 0, gyro_random_walk = 0, accel_noise_density = 0, accel_random_walk = 0;
  // Terms Kalibr has no key for, written as comments: the first Gauss-Markov term of bias
  // instability (sigma, correlation time) and the turn-on bias sigma.
  double gyro_instability_sigma = 0, gyro_instability_time_s = 0, gyro_turn_on_sigma = 0;
  double accel_instability_sigma = 0, accel_instability_time_s = 0, accel_turn_on_sigma = 0;
  // The device profile file the data came from, copied beside sensor.yaml (empty: a built-in profile).
  std::string profile_file;
};

// A number as the shortest text that reads back to the same double (0.05, not 0.050000000000000003).
inline std::string yaml_number(double value) { return fmt::format("{}", value); }

// EuRoC's sensor.yaml head: sensor_type, comment, T_BS (cols, rows, data), rate_hz.
void emit_sensor_head(YAML::Emitter& out, const char* type, const std::string& comment, const Eigen::Isometry3d& transform, double rate_hz);

class EurocDatasetWriter {
 public:
  // Creates the folders.
  EurocDatasetWriter(const std::string& root, double imu_rate_hz, const NoiseTruth& noise, const std::string& comment,
                     double world_gravity_m_s2);
  void imu(std::int64_t time_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2);
  void ground_truth(const trajectory::GroundTruthRow& row);
  void close();

 private:
  io::LineFile imu_, truth_;
};

}  // namespace vimu::host::dataset
