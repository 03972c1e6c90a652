#include "vimu/host/units.hpp"

namespace vimu::host {

ImuSampleSi to_si(const protocol::SampleRecord& sample, const protocol::DeviceInfo& info) {
  ImuSampleSi si;
  si.counter = sample.counter;
  si.sensor_time_s = static_cast<double>(sample.sensor_time_ns) * 1e-9;
  const double gyro_scale = gyro_full_scale_rad_s(info) / kQ31Scale;
  const double accel_scale = accel_full_scale_m_s2(info) / kQ31Scale;
  for (Eigen::Index axis = 0; axis < 3; ++axis) {
    const auto index = static_cast<std::size_t>(axis);
    si.gyro_rad_s[axis] = sample.gyro_fs_q31[index] * gyro_scale;
    si.accel_m_s2[axis] = sample.accel_fs_q31[index] * accel_scale;
  }
  si.temperature_degc = sample.temperature_degc_q8 / 256.0;
  si.status = sample.status;
  return si;
}

}  // namespace vimu::host
