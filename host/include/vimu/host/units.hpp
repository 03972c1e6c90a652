#pragma once
// Raw wire values to SI units, using the scales a device announces in INFO.
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "vimu/protocol/sample.hpp"

namespace vimu::host {

inline constexpr double kStandardGravity_m_s2 = 9.80665;
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kQ31Scale = 2147483648.0;  // 2^31

struct ImuSampleSi {
  std::uint32_t counter = 0;   // as on the wire (classic: 8 bits)
  double sensor_time_s = 0.0;  // sensor clock (classic: wraps every 2^32 us)
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
  double temperature_degc = 0.0;
  std::uint8_t status = 0;
};

// Full-scale ranges in SI units.
inline double gyro_full_scale_rad_s(const protocol::DeviceInfo& info) { return info.gyro_full_scale_dps * kPi / 180.0; }
inline double accel_full_scale_m_s2(const protocol::DeviceInfo& info) { return info.accel_full_scale_g * kStandardGravity_m_s2; }

// One LSB of a wire value with `bits` bits (16 on classic CAN, 32 on CAN FD and serial).
inline double gyro_lsb_rad_s(const protocol::DeviceInfo& info, unsigned bits) {
  return gyro_full_scale_rad_s(info) / static_cast<double>(std::uint64_t{1} << (bits - 1U));
}
inline double accel_lsb_m_s2(const protocol::DeviceInfo& info, unsigned bits) {
  return accel_full_scale_m_s2(info) / static_cast<double>(std::uint64_t{1} << (bits - 1U));
}

ImuSampleSi to_si(const protocol::SampleRecord& sample, const protocol::DeviceInfo& info);

}  // namespace vimu::host
