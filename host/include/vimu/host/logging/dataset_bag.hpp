#pragma once
// A synthesized dataset as a ROS 2 bag (bag_files.hpp): /imu0 (sensor_msgs/Imu with the
// profile's white-noise covariances), /ground_truth/pose (PoseStamped in "world"), /tf_static
// (each camera's pose on the IMU, at the first stamp); the caller adds /camN/image_raw through
// bag(). Each sample costs two messages.
#include <cstdint>
#include <memory>
#include <span>

#include <Eigen/Geometry>
#include "vimu/host/camera/camera_model.hpp"
#include "vimu/host/logging/bag_files.hpp"
#include "vimu/host/vio/vio_files.hpp"

namespace vimu::host::logging {

class DatasetBag {
 public:
  // Nothing when the options name no bag. cameras: the rig with intrinsics (empty: none).
  // Throws as open_bag does.
  DatasetBag(const BagOptions& options, const vio::ImuNoise& noise, std::span<const camera::CameraModel> cameras, std::int64_t start_ns);
  Ros2Bag* bag() const { return bag_.get(); }
  void sample(std::int64_t stamp_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2, std::int64_t truth_ns,
              const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation);
  // Closes the bag and writes a rosbag2 directory's metadata; throws naming a file on a write error.
  void finish();

 private:
  BagOptions options_;
  std::shared_ptr<Ros2Bag> bag_;
  std::uint16_t imu_topic_ = 0, truth_topic_ = 0;
  Covariance gyro_covariance_{}, accel_covariance_{};
};

}  // namespace vimu::host::logging
