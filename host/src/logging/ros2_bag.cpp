#include "vimu/host/logging/ros2_bag.hpp"

#include <stdexcept>

#include "vimu/host/logging/ros2_messages.hpp"

namespace vimu::host::logging {
namespace {
enum TopicType { kImu, kImage, kPose };
const ros2::MessageType& type_of(int type) {
  return type == kImu ? ros2::imu_type() : type == kImage ? ros2::image_type() : ros2::pose_stamped_type();
}
}  // namespace

std::uint16_t Ros2Bag::topic(std::optional<std::uint16_t>& schema, int type, std::string_view name, std::string_view frame_id) {
  if (!schema) schema = mcap_.add_schema(type_of(type).name, "ros2msg", type_of(type).definition);
  const std::uint16_t channel = mcap_.add_channel(*schema, name, "cdr");
  frame_ids_.resize(channel + 1U);
  frame_ids_[channel] = std::string(frame_id);
  return channel;
}

std::uint16_t Ros2Bag::imu_topic(std::string_view name, std::string_view frame_id) { return topic(imu_schema_, kImu, name, frame_id); }
std::uint16_t Ros2Bag::image_topic(std::string_view name, std::string_view frame_id) {
  return topic(image_schema_, kImage, name, frame_id);
}
std::uint16_t Ros2Bag::pose_topic(std::string_view name, std::string_view frame_id) {
  return topic(pose_schema_, kPose, name, frame_id);
}

// MCAP times are unsigned nanoseconds; a stamp before 1970 cannot be logged.
std::uint64_t Ros2Bag::log_time(std::int64_t stamp_ns) const {
  if (stamp_ns < 0) throw std::runtime_error(mcap_.path() + ": a message stamped before 1970 cannot go into an MCAP file");
  return static_cast<std::uint64_t>(stamp_ns);
}

void Ros2Bag::imu(std::uint16_t channel, std::int64_t stamp_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2) {
  const std::uint64_t t = log_time(stamp_ns);
  mcap_.write(channel, t, t, ros2::encode_imu({stamp_ns, frame_ids_.at(channel)}, gyro_rad_s, accel_m_s2));
}

void Ros2Bag::image(std::uint16_t channel, std::int64_t stamp_ns, std::uint32_t width, std::uint32_t height,
                    std::span<const std::uint8_t> pixels) {
  const std::uint64_t t = log_time(stamp_ns);
  mcap_.write(channel, t, t, ros2::encode_mono8_image({stamp_ns, frame_ids_.at(channel)}, width, height, pixels));
}

void Ros2Bag::pose(std::uint16_t channel, std::int64_t stamp_ns, const Eigen::Vector3d& position_m,
                   const Eigen::Quaterniond& orientation) {
  const std::uint64_t t = log_time(stamp_ns);
  mcap_.write(channel, t, t, ros2::encode_pose_stamped({stamp_ns, frame_ids_.at(channel)}, position_m, orientation));
}

}  // namespace vimu::host::logging
