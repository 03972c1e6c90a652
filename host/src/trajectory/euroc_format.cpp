#include "vimu/host/trajectory/euroc_format.hpp"

#include "vimu/host/text/number_format.hpp"

namespace vimu::host::trajectory {
namespace {

void append_values(std::string& out, std::initializer_list<double> values, int digits, char separator) {
  for (double value : values) {
    out += separator;
    text::append_general(out, value, digits);
  }
}

}  // namespace

std::string euroc_imu_line(std::int64_t time_ns, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
  std::string out;
  out.reserve(160);
  text::append_integer(out, time_ns);
  append_values(out, {w.x(), w.y(), w.z(), a.x(), a.y(), a.z()}, 12, ',');
  out += '\n';
  return out;
}

std::string euroc_state_line(const GroundTruthRow& r) {
  const Eigen::Quaterniond& q = r.orientation;
  std::string out;
  out.reserve(320);
  text::append_integer(out, r.time_ns);
  append_values(out, {r.position_m.x(), r.position_m.y(), r.position_m.z()}, 12, ',');
  append_values(out, {q.w(), q.x(), q.y(), q.z()}, 15, ',');
  append_values(out, {r.velocity_m_s.x(), r.velocity_m_s.y(), r.velocity_m_s.z()}, 12, ',');
  append_values(out,
                {r.gyro_bias_rad_s.x(), r.gyro_bias_rad_s.y(), r.gyro_bias_rad_s.z(), r.accel_bias_m_s2.x(), r.accel_bias_m_s2.y(),
                 r.accel_bias_m_s2.z()},
                9, ',');
  out += '\n';
  return out;
}

std::string tum_line(std::int64_t time_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  std::string out;
  out.reserve(160);
  text::append_fixed(out, static_cast<double>(time_ns) * 1e-9, 9);
  append_values(out, {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}, 9, ' ');
  out += '\n';
  return out;
}

}  // namespace vimu::host::trajectory
