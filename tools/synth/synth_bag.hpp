#pragma once
// A synthesized dataset as a ROS 2 bag (io/bag_output): /imu0 (sensor_msgs/Imu with the
// profile's white-noise covariances), /ground_truth/pose (PoseStamped in "world"), /tf_static
// (each camera's pose on the IMU, at the first stamp) and, from synth_cameras, /camN/image_raw.
#include <cstdint>
#include <memory>
#include <span>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "../io/bag_output.hpp"
#include "vimu/host/vio/vio_files.hpp"
#include "vimu/host/camera/camera_model.hpp"

namespace vimu::tools {

class SynthBag {
 public:
  // Nothing when the options name no bag. cameras: the rig with intrinsics (empty: none).
  SynthBag(const BagOptions& options, const host::vio::ImuNoise& noise, std::span<const host::camera::CameraModel> cameras,
           std::int64_t start_ns);
  host::logging::Ros2Bag* bag() const { return bag_.get(); }
  void sample(std::int64_t stamp_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2, std::int64_t truth_ns,
              const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation);
  // Closes the bag (and writes a rosbag2 directory's metadata); its message count into the report.
  void finish(nlohmann::ordered_json& report);

 private:
  BagOptions options_;
  std::shared_ptr<host::logging::Ros2Bag> bag_;
  std::uint16_t imu_topic_ = 0, truth_topic_ = 0;
  host::logging::Covariance gyro_covariance_{}, accel_covariance_{};
};

}  // namespace vimu::tools
