#pragma once
// A ROS 2 bag as one MCAP file (mcap_writer.hpp): topics of sensor_msgs/msg/Imu,
// sensor_msgs/msg/Image and geometry_msgs/msg/PoseStamped (ros2_messages.hpp), CDR-encoded,
// each message logged at its header stamp. What `vimu synth --mcap` and `vimu host --mcap` write.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/logging/mcap_writer.hpp"

namespace vimu::host::logging {

class Ros2Bag {
 public:
  explicit Ros2Bag(const std::string& path) : mcap_(path) {}
  // A topic and the frame_id its messages carry; returns the channel.
  std::uint16_t imu_topic(std::string_view topic, std::string_view frame_id);
  std::uint16_t image_topic(std::string_view topic, std::string_view frame_id);
  std::uint16_t pose_topic(std::string_view topic, std::string_view frame_id);

  void imu(std::uint16_t channel, std::int64_t stamp_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2);
  void image(std::uint16_t channel, std::int64_t stamp_ns, std::uint32_t width, std::uint32_t height,
             std::span<const std::uint8_t> pixels);
  void pose(std::uint16_t channel, std::int64_t stamp_ns, const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation);
  void flush() { mcap_.flush_chunk(); }
  void close() { mcap_.close(); }
  std::uint64_t messages() const { return mcap_.messages(); }

 private:
  std::uint16_t topic(std::optional<std::uint16_t>& schema, int type, std::string_view topic, std::string_view frame_id);
  std::uint64_t log_time(std::int64_t stamp_ns) const;
  McapWriter mcap_;
  std::optional<std::uint16_t> imu_schema_, image_schema_, pose_schema_;
  std::vector<std::string> frame_ids_;  // per channel
};

}  // namespace vimu::host::logging
