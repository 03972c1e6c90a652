#include "vimu/host/logging/ros2_messages.hpp"

#include <cstring>

namespace vimu::host::logging::ros2 {
namespace {

// XCDR1, little endian: a 4-byte encapsulation header (0x00 0x01: CDR_LE), then each primitive
// aligned to its size counted from the end of that header.
class CdrWriter {
 public:
  CdrWriter() { out_ = {0x00, 0x01, 0x00, 0x00}; }
  template <class T>
  CdrWriter& put(T value) {
    while ((out_.size() - 4) % sizeof(T) != 0) out_.push_back(0);
    std::uint8_t bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));  // the host is little endian (x86, Cortex-M)
    out_.insert(out_.end(), bytes, bytes + sizeof(T));
    return *this;
  }
  CdrWriter& string(std::string_view text) {  // length with the NUL, the bytes, the NUL
    put(static_cast<std::uint32_t>(text.size() + 1));
    out_.insert(out_.end(), text.begin(), text.end());
    out_.push_back(0);
    return *this;
  }
  CdrWriter& header(const Header& h) {
    std::int64_t sec = h.stamp_ns / 1000000000, nsec = h.stamp_ns % 1000000000;
    if (nsec < 0) {
      nsec += 1000000000;
      --sec;
    }
    put(static_cast<std::int32_t>(sec)).put(static_cast<std::uint32_t>(nsec));
    return string(h.frame_id);
  }
  CdrWriter& vector3(const Eigen::Vector3d& v) { return put(v.x()).put(v.y()).put(v.z()); }
  CdrWriter& quaternion(const Eigen::Quaterniond& q) { return put(q.x()).put(q.y()).put(q.z()).put(q.w()); }
  CdrWriter& covariance(const std::array<double, 9>& c) {
    for (const double v : c) put(v);
    return *this;
  }
  CdrWriter& octets(std::span<const std::uint8_t> data) {
    put(static_cast<std::uint32_t>(data.size()));
    out_.insert(out_.end(), data.begin(), data.end());
    return *this;
  }
  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  std::vector<std::uint8_t> out_;
};

constexpr std::string_view kSeparator = "================================================================================\n";

std::string with_dependencies(std::string_view main, std::initializer_list<std::pair<std::string_view, std::string_view>> deps) {
  std::string text(main);
  for (const auto& [name, definition] : deps) {
    text += kSeparator;
    text += "MSG: ";
    text += name;
    text += "\n";
    text += definition;
  }
  return text;
}

constexpr std::string_view kHeader = "builtin_interfaces/Time stamp\nstring frame_id\n";
constexpr std::string_view kTime = "int32 sec\nuint32 nanosec\n";
constexpr std::string_view kQuaternion = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
constexpr std::string_view kVector3 = "float64 x\nfloat64 y\nfloat64 z\n";
constexpr std::string_view kPoint = "float64 x\nfloat64 y\nfloat64 z\n";
constexpr std::string_view kPose = "Point position\nQuaternion orientation\n";

}  // namespace

const MessageType& imu_type() {
  static const std::string definition = with_dependencies(
      "std_msgs/Header header\n"
      "geometry_msgs/Quaternion orientation\n"
      "float64[9] orientation_covariance\n"
      "geometry_msgs/Vector3 angular_velocity\n"
      "float64[9] angular_velocity_covariance\n"
      "geometry_msgs/Vector3 linear_acceleration\n"
      "float64[9] linear_acceleration_covariance\n",
      {{"std_msgs/Header", kHeader},
       {"builtin_interfaces/Time", kTime},
       {"geometry_msgs/Quaternion", kQuaternion},
       {"geometry_msgs/Vector3", kVector3}});
  static const MessageType type{"sensor_msgs/msg/Imu", definition};
  return type;
}

const MessageType& image_type() {
  static const std::string definition = with_dependencies(
      "std_msgs/Header header\n"
      "uint32 height\n"
      "uint32 width\n"
      "string encoding\n"
      "uint8 is_bigendian\n"
      "uint32 step\n"
      "uint8[] data\n",
      {{"std_msgs/Header", kHeader}, {"builtin_interfaces/Time", kTime}});
  static const MessageType type{"sensor_msgs/msg/Image", definition};
  return type;
}

const MessageType& pose_stamped_type() {
  static const std::string definition = with_dependencies(
      "std_msgs/Header header\n"
      "Pose pose\n",
      {{"std_msgs/Header", kHeader},
       {"builtin_interfaces/Time", kTime},
       {"geometry_msgs/Pose", kPose},
       {"geometry_msgs/Point", kPoint},
       {"geometry_msgs/Quaternion", kQuaternion}});
  static const MessageType type{"geometry_msgs/msg/PoseStamped", definition};
  return type;
}

const MessageType& tf_message_type() {
  static const std::string definition =
      with_dependencies("geometry_msgs/TransformStamped[] transforms\n",
                        {{"geometry_msgs/TransformStamped", "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"},
                         {"std_msgs/Header", kHeader},
                         {"builtin_interfaces/Time", kTime},
                         {"geometry_msgs/Transform", "Vector3 translation\nQuaternion rotation\n"},
                         {"geometry_msgs/Vector3", kVector3},
                         {"geometry_msgs/Quaternion", kQuaternion}});
  static const MessageType type{"tf2_msgs/msg/TFMessage", definition};
  return type;
}

std::vector<std::uint8_t> encode_imu(const Header& header, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2,
                                     const std::array<double, 9>& gyro_covariance, const std::array<double, 9>& accel_covariance) {
  std::array<double, 9> no_orientation{};
  no_orientation[0] = -1;
  CdrWriter w;
  w.header(header).quaternion(Eigen::Quaterniond::Identity()).covariance(no_orientation);
  w.vector3(gyro_rad_s).covariance(gyro_covariance).vector3(accel_m_s2).covariance(accel_covariance);
  return w.take();
}

std::vector<std::uint8_t> encode_mono8_image(const Header& header, std::uint32_t width, std::uint32_t height,
                                             std::span<const std::uint8_t> pixels) {
  CdrWriter w;
  w.header(header).put(height).put(width).string("mono8").put(std::uint8_t{0}).put(width).octets(pixels);
  return w.take();
}

std::vector<std::uint8_t> encode_pose_stamped(const Header& header, const Eigen::Vector3d& position_m,
                                              const Eigen::Quaterniond& orientation) {
  CdrWriter w;
  w.header(header).vector3(position_m).quaternion(orientation);
  return w.take();
}

std::vector<std::uint8_t> encode_tf_message(std::span<const TransformStamped> transforms) {
  CdrWriter w;
  w.put(static_cast<std::uint32_t>(transforms.size()));
  for (const TransformStamped& t : transforms) w.header(t.header).string(t.child_frame_id).vector3(t.translation_m).quaternion(t.rotation);
  return w.take();
}

}  // namespace vimu::host::logging::ros2
