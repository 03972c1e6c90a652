#pragma once
// The calibration files a visual-inertial estimator starts from, as each reads them: Kalibr's
// imu.yaml and camchain.yaml (its config reader's types: floats for every real, cam_overlaps),
// VINS-Mono's IMU noise, OpenVINS's kalibr_imu_chain.yaml, kalibr_imucam_chain.yaml and
// estimator_config.yaml (OpenCV FileStorage: %YAML:1.0), and Basalt's calibration JSON (cereal:
// T_imu_cam, intrinsics, noise). One writer of each for every command that hands noise or a rig to a VIO; the texts are
// returned, the caller writes them.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "vimu/host/camera/camera_model.hpp"

namespace vimu::host::vio {

// A continuous-time noise value (Kalibr's units) and what it is, for the comment beside it.
struct NoiseValue {
  double value = 0;
  std::string note;
};

// An IMU's noise as a VIO takes it: one value per sensor (the largest axis) with its note, and
// per axis where the estimator takes axes (Basalt).
struct ImuNoise {
  NoiseValue gyro_noise_density;   // rad/s/sqrt(Hz)
  NoiseValue gyro_random_walk;     // rad/s^2/sqrt(Hz)
  NoiseValue accel_noise_density;  // m/s^2/sqrt(Hz)
  NoiseValue accel_random_walk;    // m/s^3/sqrt(Hz)
  std::array<double, 3> gyro_noise_density_axes{}, gyro_random_walk_axes{}, accel_noise_density_axes{}, accel_random_walk_axes{};
  double rate_hz = 0;
  std::string topic = "/imu0";
  std::string comment;  // lines written as YAML comments before the values (no '#')
};

// A real as text YAML 1.1 readers (PyYAML, Kalibr) take as a float: always with a '.'
// (460.0, 1.0e-05); the shortest text that reads back to the same double, or with
// significant_digits > 0 that many (noise values: the Q32 configuration's last digits are noise).
std::string float_text(double value, int significant_digits = 0);

std::string kalibr_imu_yaml(const ImuNoise& noise);
std::string vins_imu_yaml(const ImuNoise& noise);
std::string openvins_imu_chain_yaml(const ImuNoise& noise);

// The IMU noise files a command writes on request, as one table: the option that names one,
// what it is (for --help), and its text. A new estimator's noise file is a row here and its
// writer above.
struct ImuNoiseWriter {
  const char* option;
  const char* description;
  std::string (*text)(const ImuNoise& noise);
};
enum class ImuNoiseFile : std::uint8_t { Kalibr, Vins, OpenVins };
inline constexpr std::array<ImuNoiseWriter, 3> kImuNoiseWriters{{
    {"--kalibr", "write a Kalibr imu.yaml", &kalibr_imu_yaml},
    {"--vins", "write a VINS-Mono/VINS-Fusion snippet (acc_n, acc_w, gyr_n, gyr_w)", &vins_imu_yaml},
    {"--openvins", "write an OpenVINS kalibr_imu_chain.yaml", &openvins_imu_chain_yaml},
}};
constexpr std::size_t index(ImuNoiseFile file) { return static_cast<std::size_t>(file); }
// Kalibr's camchain-imucam: T_cam_imu, T_cn_cnm1 from cam1 on, cam_overlaps (the cameras whose
// views overlap this one's at 2 to 20 m), timeshift_cam_imu; cameras named cam0, cam1, ...
std::string kalibr_camchain_yaml(std::span<const camera::CameraModel> cameras);
std::string openvins_imucam_chain_yaml(std::span<const camera::CameraModel> cameras);
// OpenVINS's estimator settings for this rig (ideal calibration: nothing calibrated online),
// naming the two chain files beside it.
std::string openvins_estimator_config_yaml(std::span<const camera::CameraModel> cameras, double camera_rate_hz, double gravity_m_s2);
// Basalt's calibration (cereal JSON, "value0"): T_imu_cam, pinhole-radtan8 / kb4 / pinhole
// intrinsics (radtan8's rpmax: the radius where the distortion folds), the noise per axis.
std::string basalt_calibration_json(std::span<const camera::CameraModel> cameras, const ImuNoise& noise);

// Writes into `root`: imu.yaml always; with cameras camchain.yaml, basalt_calibration.json and
// openvins/ (estimator_config.yaml, kalibr_imu_chain.yaml, kalibr_imucam_chain.yaml). Throws
// naming the file on a write error.
void write_vio_files(const std::string& root, std::span<const camera::CameraModel> cameras, const ImuNoise& noise, double camera_rate_hz,
                     double gravity_m_s2);

}  // namespace vimu::host::vio
