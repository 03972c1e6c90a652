#pragma once
// ROS 2 messages as CDR (XCDR1 little endian, the rmw default) and their ros2msg schema texts,
// for MCAP bags: sensor_msgs/msg/Imu, sensor_msgs/msg/Image (mono8), geometry_msgs/msg/PoseStamped,
// tf2_msgs/msg/TFMessage.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace vimu::host::logging::ros2 {

struct Header {
  std::int64_t stamp_ns = 0;  // builtin_interfaces/Time: sec = floor(ns / 1e9), nanosec the rest
  std::string frame_id;
};

// A message type: its name ("sensor_msgs/msg/Imu") and its ros2msg definition with every
// dependency after a "MSG: pkg/Type" separator, as rosbag2 stores it.
struct MessageType {
  std::string_view name;
  std::string_view definition;
};
const MessageType& imu_type();
const MessageType& image_type();
const MessageType& pose_stamped_type();
const MessageType& tf_message_type();

// geometry_msgs/TransformStamped: the child frame's pose in header.frame_id.
struct TransformStamped {
  Header header;
  std::string child_frame_id;
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

// Covariance -1 in element 0: "orientation not provided" (REP 145); the others as given
// (zero: unknown, as most drivers write).
std::vector<std::uint8_t> encode_imu(const Header& header, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2,
                                     const std::array<double, 9>& gyro_covariance = {}, const std::array<double, 9>& accel_covariance = {});
std::vector<std::uint8_t> encode_mono8_image(const Header& header, std::uint32_t width, std::uint32_t height,
                                             std::span<const std::uint8_t> pixels);
std::vector<std::uint8_t> encode_pose_stamped(const Header& header, const Eigen::Vector3d& position_m,
                                              const Eigen::Quaterniond& orientation);
std::vector<std::uint8_t> encode_tf_message(std::span<const TransformStamped> transforms);

}  // namespace vimu::host::logging::ros2
