#include "vimu/host/logging/dataset_bag.hpp"

#include <vector>

namespace vimu::host::logging {
namespace {

// A white noise density N as the variance of one sample at rate f: N^2 f.
Covariance sample_covariance(const std::array<double, 3>& density, double rate_hz) {
  return diagonal_covariance({density[0] * density[0] * rate_hz, density[1] * density[1] * rate_hz, density[2] * density[2] * rate_hz});
}

}  // namespace

DatasetBag::DatasetBag(const BagOptions& options, const vio::ImuNoise& noise, std::span<const camera::CameraModel> cameras,
                       std::int64_t start_ns)
    : options_(options), bag_(open_bag(options)) {
  if (!bag_) return;
  imu_topic_ = bag_->imu_topic("/imu0", "imu0");
  truth_topic_ = bag_->pose_topic("/ground_truth/pose", "world");
  gyro_covariance_ = sample_covariance(noise.gyro_noise_density_axes, noise.rate_hz);
  accel_covariance_ = sample_covariance(noise.accel_noise_density_axes, noise.rate_hz);
  if (cameras.empty()) return;
  std::vector<StaticTransform> transforms;
  for (const camera::CameraModel& m : cameras) transforms.push_back({"imu0", m.name, m.body_to_camera});
  bag_->tf_static(start_ns, transforms);
}

void DatasetBag::sample(std::int64_t stamp_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2, std::int64_t truth_ns,
                        const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation) {
  if (!bag_) return;
  bag_->imu(imu_topic_, stamp_ns, gyro_rad_s, accel_m_s2, gyro_covariance_, accel_covariance_);
  bag_->pose(truth_topic_, truth_ns, position_m, orientation);
}

void DatasetBag::finish() {
  if (!bag_) return;
  bag_->close();
  finish_bag(options_, *bag_);
}

}  // namespace vimu::host::logging
