#include "vimu/host/dataset/euroc_dataset.hpp"

#include <filesystem>
#include <stdexcept>

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

namespace vimu::host::dataset {

// By yaml-cpp, so that any comment text (a file name with quotes, colons, newlines) stays one
// valid string.
void emit_sensor_head(YAML::Emitter& out, const char* type, const std::string& comment, const Eigen::Isometry3d& transform,
                      double rate_hz) {
  out << YAML::Key << "sensor_type" << YAML::Value << type;
  out << YAML::Key << "comment" << YAML::Value << YAML::DoubleQuoted << comment;
  out << YAML::Key << "T_BS" << YAML::Comment("Sensor extrinsics wrt. the body-frame.") << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "cols" << YAML::Value << 4 << YAML::Key << "rows" << YAML::Value << 4;
  out << YAML::Key << "data" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  const Eigen::Matrix4d m = transform.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out << yaml_number(m(r, c));
  }
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "rate_hz" << YAML::Value << yaml_number(rate_hz);
}

namespace {

std::string imu_sensor_yaml(const std::string& comment, double rate_hz, const NoiseTruth& noise) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::Comment("Default imu sensor yaml file") << YAML::Newline << YAML::BeginMap;
  emit_sensor_head(out, "imu", comment, Eigen::Isometry3d::Identity(), rate_hz);
  auto entry = [&](const char* key, double value, const char* unit) {
    out << YAML::Key << key << YAML::Value << value << YAML::Comment(unit);
  };
  entry("gyroscope_noise_density", noise.gyro_noise_density, "[ rad / s / sqrt(Hz) ] (gyro white noise; 0 = off)");
  entry("gyroscope_random_walk", noise.gyro_random_walk, "[ rad / s^2 / sqrt(Hz) ] (gyro bias diffusion)");
  entry("accelerometer_noise_density", noise.accel_noise_density, "[ m / s^2 / sqrt(Hz) ] (accel white noise)");
  entry("accelerometer_random_walk", noise.accel_random_walk, "[ m / s^3 / sqrt(Hz) ] (accel bias diffusion)");
  out << YAML::EndMap;
  std::string text = std::string(out.c_str()) + "\n";
  text += fmt::format(
      "# The true noise of the synthesized data above (Kalibr units, continuous time). Also in the data (no Kalibr key):\n"
      "# gyro bias instability {:.9g} rad/s (Gauss-Markov, tau {:.6g} s), turn-on bias sigma {:.9g} rad/s; accel bias\n"
      "# instability {:.9g} m/s^2 (tau {:.6g} s), turn-on bias sigma {:.9g} m/s^2. The ground truth's b_w and b_a\n"
      "# columns are the total biases added.\n",
      noise.gyro_instability_sigma, noise.gyro_instability_time_s, noise.gyro_turn_on_sigma, noise.accel_instability_sigma,
      noise.accel_instability_time_s, noise.accel_turn_on_sigma);
  if (!noise.profile_file.empty()) {
    text +=
        "# Every term of every axis (more Gauss-Markov terms, sinusoids, the output filter and LSB): vimu_profile.yaml\n"
        "# beside this file, a copy of the profile file named in the comment.\n";
  }
  return text;
}

}  // namespace

EurocDatasetWriter::EurocDatasetWriter(const std::string& root, double imu_rate_hz, const NoiseTruth& noise, const std::string& comment,
                                       double world_gravity_m_s2) {
  namespace fs = std::filesystem;
  const fs::path mav = fs::path(root) / "mav0";
  std::error_code error;
  for (const char* folder : {"imu0", "state_groundtruth_estimate0"}) {
    fs::create_directories(mav / folder, error);
    if (error) throw std::runtime_error("cannot create " + (mav / folder).string() + ": " + error.message());
  }
  imu_.open((mav / "imu0" / "data.csv").string());
  imu_.write(trajectory::kEurocImuHeader);
  truth_.open((mav / "state_groundtruth_estimate0" / "data.csv").string());
  truth_.write(trajectory::kEurocStateHeader);
  truth_.write(fmt::format("{}{:.9g}\n", trajectory::kGravityComment, world_gravity_m_s2));
  const std::string described = noise.profile_file.empty() ? comment : comment + " (profile file " + noise.profile_file + ")";
  io::write_whole_file((mav / "imu0" / "sensor.yaml").string(), imu_sensor_yaml(described, imu_rate_hz, noise));
  if (!noise.profile_file.empty()) {
    fs::copy_file(noise.profile_file, mav / "imu0" / "vimu_profile.yaml", fs::copy_options::overwrite_existing, error);
    if (error) throw std::runtime_error("cannot copy " + noise.profile_file + ": " + error.message());
  }
}

void EurocDatasetWriter::imu(std::int64_t time_ns, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
  imu_.write(trajectory::euroc_imu_line(time_ns, w, a));
}

void EurocDatasetWriter::ground_truth(const trajectory::GroundTruthRow& row) { truth_.write(trajectory::euroc_state_line(row)); }

void EurocDatasetWriter::close() {
  imu_.close();
  truth_.close();
}

}  // namespace vimu::host::dataset
