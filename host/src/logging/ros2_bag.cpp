#include "vimu/host/logging/ros2_bag.hpp"

#include <algorithm>
#include <stdexcept>

#include "vimu/host/logging/ros2_messages.hpp"

namespace vimu::host::logging {
namespace {

enum TopicType { kImu, kImage, kPose, kTf };
const ros2::MessageType& type_of(int type) {
  switch (type) {
    case kImu:
      return ros2::imu_type();
    case kImage:
      return ros2::image_type();
    case kTf:
      return ros2::tf_message_type();
    default:
      return ros2::pose_stamped_type();
  }
}

// The QoS a recorder would offer (rosbag2's names, its version-9 YAML): reliable; volatile, or
// transient-local for a latched topic (/tf_static); infinite deadline, lifespan and lease.
std::string qos_yaml(bool latched, const std::string& indent) {
  const std::string infinite = "\n" + indent + "    sec: 9223372036\n" + indent + "    nsec: 854775807";
  return indent + "- history: " + (latched ? "keep_last" : "unknown") + "\n" + indent + "  depth: " + (latched ? "1" : "0") + "\n" +
         indent + "  reliability: reliable\n" + indent + "  durability: " + (latched ? "transient_local" : "volatile") + "\n" + indent +
         "  deadline:" + infinite + "\n" + indent + "  lifespan:" + infinite + "\n" + indent + "  liveliness: automatic\n" + indent +
         "  liveliness_lease_duration:" + infinite + "\n" + indent + "  avoid_ros_namespace_conventions: false";
}

// A YAML double-quoted scalar: any name (a colon, a quote, a newline) stays one string.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[static_cast<unsigned char>(c) >> 4U];
      out += kHex[static_cast<unsigned char>(c) & 15U];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

Covariance unknown_covariance() {
  Covariance c{};
  c[0] = -1;
  return c;
}

Covariance diagonal_covariance(const std::array<double, 3>& variances) {
  Covariance c{};
  for (std::size_t i = 0; i < 3; ++i) c[4 * i] = variances[i];
  return c;
}

std::uint16_t Ros2Bag::topic(std::optional<std::uint16_t>& schema, int type, std::string_view name, std::string_view frame_id,
                             bool latched) {
  if (!schema) schema = mcap_.add_schema(type_of(type).name, "ros2msg", type_of(type).definition);
  const std::uint16_t channel = mcap_.add_channel(*schema, name, "cdr", {{"offered_qos_profiles", qos_yaml(latched, "")}});
  topics_.resize(channel);
  topics_[channel - 1U] = {std::string(name), std::string(type_of(type).name), std::string(frame_id), latched, 0};
  return channel;
}

std::uint16_t Ros2Bag::imu_topic(std::string_view name, std::string_view frame_id) { return topic(imu_schema_, kImu, name, frame_id); }
std::uint16_t Ros2Bag::image_topic(std::string_view name, std::string_view frame_id) {
  return topic(image_schema_, kImage, name, frame_id);
}
std::uint16_t Ros2Bag::pose_topic(std::string_view name, std::string_view frame_id) { return topic(pose_schema_, kPose, name, frame_id); }

// MCAP times are unsigned nanoseconds; a stamp before 1970 cannot be logged.
std::uint64_t Ros2Bag::log_time(std::int64_t stamp_ns) const {
  if (stamp_ns < 0) throw std::runtime_error(mcap_.path() + ": a message stamped before 1970 cannot go into an MCAP file");
  return static_cast<std::uint64_t>(stamp_ns);
}

void Ros2Bag::write(std::uint16_t channel, std::uint64_t t, std::span<const std::uint8_t> data) {
  mcap_.write(channel, t, t, data);
  first_ns_ = mcap_.messages() == 1 ? t : std::min(first_ns_, t);
  last_ns_ = std::max(last_ns_, t);
  ++topics_.at(channel - 1U).count;
}

void Ros2Bag::imu(std::uint16_t channel, std::int64_t stamp_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2,
                  const Covariance& gyro_covariance, const Covariance& accel_covariance) {
  write(channel, log_time(stamp_ns),
        ros2::encode_imu({stamp_ns, topics_.at(channel - 1U).frame_id}, gyro_rad_s, accel_m_s2, gyro_covariance, accel_covariance));
}

void Ros2Bag::image(std::uint16_t channel, std::int64_t stamp_ns, std::uint32_t width, std::uint32_t height,
                    std::span<const std::uint8_t> pixels) {
  write(channel, log_time(stamp_ns), ros2::encode_mono8_image({stamp_ns, topics_.at(channel - 1U).frame_id}, width, height, pixels));
}

void Ros2Bag::pose(std::uint16_t channel, std::int64_t stamp_ns, const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation) {
  write(channel, log_time(stamp_ns), ros2::encode_pose_stamped({stamp_ns, topics_.at(channel - 1U).frame_id}, position_m, orientation));
}

void Ros2Bag::tf_static(std::int64_t stamp_ns, std::span<const StaticTransform> transforms) {
  if (!tf_channel_) tf_channel_ = topic(tf_schema_, kTf, "/tf_static", "", true);
  std::vector<ros2::TransformStamped> list;
  for (const StaticTransform& t : transforms) {
    list.push_back(
        {{stamp_ns, t.parent_frame}, t.child_frame, t.parent_from_child.translation(), Eigen::Quaterniond(t.parent_from_child.linear())});
  }
  write(*tf_channel_, log_time(stamp_ns), ros2::encode_tf_message(list));
}

std::string Ros2Bag::rosbag2_metadata(const std::string& relative_path) const {
  const std::uint64_t duration = mcap_.messages() == 0 ? 0 : last_ns_ - first_ns_;
  const std::string start = std::to_string(mcap_.messages() == 0 ? 0 : first_ns_);
  std::string yaml =
      "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n  duration:\n    nanoseconds: " + std::to_string(duration) +
      "\n  starting_time:\n    nanoseconds_since_epoch: " + start + "\n  message_count: " + std::to_string(mcap_.messages()) +
      "\n  topics_with_message_count:\n";
  for (const Topic& t : topics_) {
    yaml += "    - topic_metadata:\n        name: " + quoted(t.name) + "\n        type: " + t.type +
            "\n        serialization_format: cdr\n        offered_qos_profiles:\n" + qos_yaml(t.latched, "          ") +
            "\n        type_description_hash: \"\"\n      message_count: " + std::to_string(t.count) + "\n";
  }
  yaml += "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - " + quoted(relative_path) +
          "\n  files:\n    - path: " + quoted(relative_path) + "\n      starting_time:\n        nanoseconds_since_epoch: " + start +
          "\n      duration:\n        nanoseconds: " + std::to_string(duration) +
          "\n      message_count: " + std::to_string(mcap_.messages()) + "\n  custom_data: ~\n  ros_distro: \"\"\n";
  return yaml;
}

}  // namespace vimu::host::logging
