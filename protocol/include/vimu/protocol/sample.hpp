#pragma once
// The sample record shared by every encoding, and the device description (INFO).
//
// Values are fractions of the device's full scale in Q31: physical = q31 / 2^31 * full_scale.
// CAN FD and serial carry all 32 bits; classic CAN carries the top 16 (q31 >> 16, rounded),
// so a classic value decodes to a Q31 number whose low 16 bits are zero. One record type
// means one SI conversion for all links.
#include <array>
#include <cstddef>
#include <cstdint>

namespace vimu::protocol {

inline constexpr std::uint8_t kProtocolVersion = 2;

// Status flags (the classic TIME frame carries exactly these four bits).
inline constexpr std::uint8_t kStatusGyroSaturated = 0x01;
inline constexpr std::uint8_t kStatusAccelSaturated = 0x02;
inline constexpr std::uint8_t kStatusSyncInSeen = 0x04;
inline constexpr std::uint8_t kStatusFault = 0x08;
inline constexpr std::uint8_t kStatusAllFlags = 0x0F;

struct SampleRecord {
  std::uint32_t counter = 0;                   // sample counter; classic carries the low 8 bits
  std::uint64_t sensor_time_ns = 0;            // sensor clock; classic carries microseconds mod 2^32
  std::array<std::int32_t, 3> gyro_fs_q31{};   // x, y, z as Q31 fraction of gyro full scale
  std::array<std::int32_t, 3> accel_fs_q31{};  // x, y, z as Q31 fraction of accel full scale
  std::int16_t temperature_degc_q8 = 0;        // degC * 256; classic carries 1/16 degC
  std::uint8_t status = 0;                     // kStatus* bits

  friend constexpr bool operator==(const SampleRecord&, const SampleRecord&) = default;
};

// One of a sample's six values by index: 0-2 the gyro's x y z, 3-5 the accelerometer's.
constexpr std::int32_t& axis_value(SampleRecord& sample, std::size_t axis) {
  return axis < 3 ? sample.gyro_fs_q31[axis] : sample.accel_fs_q31[axis - 3];
}
constexpr std::int32_t axis_value(const SampleRecord& sample, std::size_t axis) {
  return axis < 3 ? sample.gyro_fs_q31[axis] : sample.accel_fs_q31[axis - 3];
}

// What a receiver needs to decode without out-of-band configuration.
struct DeviceInfo {
  std::uint8_t protocol_version = kProtocolVersion;
  std::uint8_t profile_id = 0;
  std::uint16_t output_rate_hz = 0;
  std::uint16_t gyro_full_scale_dps = 0;  // +- range in deg/s
  std::uint8_t accel_full_scale_g = 0;    // +- range in standard gravities (9.80665 m/s^2)
  std::uint8_t firmware_major = 0;
  std::uint8_t firmware_minor = 0;
  std::uint32_t config_hash = 0;

  friend constexpr bool operator==(const DeviceInfo&, const DeviceInfo&) = default;
};

// Round-half-up narrowing with saturation: the rounding policy of every wire reduction.
constexpr std::int16_t round_shift_saturate16(std::int32_t value, unsigned shift) {
  const std::int64_t half = std::int64_t{1} << (shift - 1U);
  const std::int64_t shifted = (static_cast<std::int64_t>(value) + half) >> shift;
  if (shifted > INT16_MAX) return INT16_MAX;
  if (shifted < INT16_MIN) return INT16_MIN;
  return static_cast<std::int16_t>(shifted);
}

}  // namespace vimu::protocol
