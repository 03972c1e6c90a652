#pragma once
// A ROS 2 bag as one MCAP file (mcap_writer.hpp): topics of sensor_msgs/msg/Imu,
// sensor_msgs/msg/Image, geometry_msgs/msg/PoseStamped and tf2_msgs/msg/TFMessage
// (ros2_messages.hpp), CDR-encoded, each message logged at its header stamp, each channel with
// the offered_qos_profiles MCAP's ros2 profile requires. As a rosbag2 bag directory it also
// takes the metadata.yaml rosbag2 reads (write_rosbag2_metadata). What `vimu synth --mcap` and
// `vimu host --mcap` write.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/logging/mcap_writer.hpp"

namespace vimu::host::logging {

// A covariance a Imu message carries: row-major 3 x 3; unknown() is REP 145's -1 in element 0.
using Covariance = std::array<double, 9>;
Covariance unknown_covariance();
Covariance diagonal_covariance(const std::array<double, 3>& variances);

// A transform /tf_static holds: child's pose in parent (p_parent = T p_child).
struct StaticTransform {
  std::string parent_frame, child_frame;
  Eigen::Isometry3d parent_from_child = Eigen::Isometry3d::Identity();
};

class Ros2Bag {
 public:
  explicit Ros2Bag(const std::string& path, ChunkCompression compression = {}) : mcap_(path, std::move(compression)) {}
  // A topic and the frame_id its messages carry; returns the channel.
  std::uint16_t imu_topic(std::string_view topic, std::string_view frame_id);
  std::uint16_t image_topic(std::string_view topic, std::string_view frame_id);
  std::uint16_t pose_topic(std::string_view topic, std::string_view frame_id);

  // Covariances: the measurement noise per sample, or unknown_covariance().
  void imu(std::uint16_t channel, std::int64_t stamp_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2,
           const Covariance& gyro_covariance = unknown_covariance(), const Covariance& accel_covariance = unknown_covariance());
  void image(std::uint16_t channel, std::int64_t stamp_ns, std::uint32_t width, std::uint32_t height, std::span<const std::uint8_t> pixels);
  void pose(std::uint16_t channel, std::int64_t stamp_ns, const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation);
  // One /tf_static message (latched: transient-local QoS) with every transform, at stamp_ns.
  void tf_static(std::int64_t stamp_ns, std::span<const StaticTransform> transforms);
  void flush() { mcap_.flush_chunk(); }
  void close() { mcap_.close(); }
  std::uint64_t messages() const { return mcap_.messages(); }

  // rosbag2's metadata.yaml (its version 9) for this bag as the file `relative_path` of a bag
  // directory: topics with their types, QoS and counts, start and duration. After close().
  std::string rosbag2_metadata(const std::string& relative_path) const;

 private:
  struct Topic {
    std::string name, type, frame_id;
    bool latched = false;
    std::uint64_t count = 0;
  };
  std::uint16_t topic(std::optional<std::uint16_t>& schema, int type, std::string_view topic, std::string_view frame_id,
                      bool latched = false);
  std::uint64_t log_time(std::int64_t stamp_ns) const;
  void write(std::uint16_t channel, std::uint64_t time_ns, std::span<const std::uint8_t> data);
  McapWriter mcap_;
  std::optional<std::uint16_t> imu_schema_, image_schema_, pose_schema_, tf_schema_;
  std::vector<Topic> topics_;  // per channel - 1
  std::optional<std::uint16_t> tf_channel_;
  std::uint64_t first_ns_ = 0, last_ns_ = 0;
};

}  // namespace vimu::host::logging
