#pragma once
// The classic frames as a table of signals (Intel byte order, start bit = LSB): the single
// description from which `vimu dbc` writes protocol/vimu.dbc. A unit test extracts every
// signal with a generic bit reader from frames made by classic::encode_* and compares it
// with the encoder's input, so this table and the encoder cannot drift apart.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vimu/protocol/ids.hpp"

namespace vimu::protocol::classic {

// How a signal's raw value becomes a physical one (the factor depends on the profile).
enum class SignalScale : std::uint8_t {
  Raw,               // factor 1
  GyroLsb,           // full scale rad/s / 2^15
  AccelLsb,          // full scale m/s^2 / 2^15
  TemperatureLsb,    // 1/16 degC
  Microseconds,      // 1e-6 s
  GyroFdLsb,         // full scale rad/s / 2^31 (CAN FD, serial)
  AccelFdLsb,        // full scale m/s^2 / 2^31
  TemperatureFdLsb,  // 1/256 degC
  Nanoseconds,       // 1e-9 s
};

inline constexpr std::int8_t kNotMultiplexed = -1;
inline constexpr std::int8_t kMultiplexor = -2;

struct SignalSpec {
  FrameKind kind;
  std::string_view name;
  std::uint16_t start_bit;  // up to 511 in a 64-byte CAN FD frame
  std::uint8_t bit_length;
  bool is_signed;
  SignalScale scale;
  std::int8_t mux_page;  // page for multiplexed INFO signals, or kNotMultiplexed / kMultiplexor
  std::string_view unit;
  std::string_view comment;
  std::string_view value_table;  // DBC VAL_ entries, empty for none
};

inline constexpr std::string_view kFlagValues = R"(0 "clear" 1 "set")";
inline constexpr std::string_view kProfileIdValues = R"(0 "custom" 1 "course" 2 "euroc-adis16448" 3 "icm-42688-p" 4 "bmi088")";

inline constexpr SignalSpec kSignals[] = {
    {FrameKind::Rate, "Crc", 0, 8, false, SignalScale::Raw, kNotMultiplexed, "", "CRC-8/SAE-J1850 over id low, id high, bytes 1-7", ""},
    {FrameKind::Rate, "Counter", 8, 8, false, SignalScale::Raw, kNotMultiplexed, "", "Sample counter, same in RATE and ACCEL", ""},
    {FrameKind::Rate, "GyroX", 16, 16, true, SignalScale::GyroLsb, kNotMultiplexed, "rad/s", "Angular rate about x", ""},
    {FrameKind::Rate, "GyroY", 32, 16, true, SignalScale::GyroLsb, kNotMultiplexed, "rad/s", "Angular rate about y", ""},
    {FrameKind::Rate, "GyroZ", 48, 16, true, SignalScale::GyroLsb, kNotMultiplexed, "rad/s", "Angular rate about z", ""},
    {FrameKind::Accel, "Crc", 0, 8, false, SignalScale::Raw, kNotMultiplexed, "", "CRC-8/SAE-J1850 over id low, id high, bytes 1-7", ""},
    {FrameKind::Accel, "Counter", 8, 8, false, SignalScale::Raw, kNotMultiplexed, "", "Sample counter, same in RATE and ACCEL", ""},
    {FrameKind::Accel, "AccelX", 16, 16, true, SignalScale::AccelLsb, kNotMultiplexed, "m/s^2", "Specific force along x", ""},
    {FrameKind::Accel, "AccelY", 32, 16, true, SignalScale::AccelLsb, kNotMultiplexed, "m/s^2", "Specific force along y", ""},
    {FrameKind::Accel, "AccelZ", 48, 16, true, SignalScale::AccelLsb, kNotMultiplexed, "m/s^2", "Specific force along z", ""},
    {FrameKind::Time, "SampleCrc", 0, 16, false, SignalScale::Raw, kNotMultiplexed, "",
     "CRC-16/M17 over TIME id low, id high, RATE bytes 1-7, ACCEL bytes 1-7, TIME bytes 2-7", ""},
    {FrameKind::Time, "SensorTime", 16, 32, false, SignalScale::Microseconds, kNotMultiplexed, "s",
     "Sensor clock, microseconds modulo 2^32", ""},
    {FrameKind::Time, "Temperature", 48, 12, true, SignalScale::TemperatureLsb, kNotMultiplexed, "degC", "Die temperature", ""},
    {FrameKind::Time, "GyroSaturated", 60, 1, false, SignalScale::Raw, kNotMultiplexed, "", "A gyro axis is at full scale", kFlagValues},
    {FrameKind::Time, "AccelSaturated", 61, 1, false, SignalScale::Raw, kNotMultiplexed, "", "An accel axis is at full scale", kFlagValues},
    {FrameKind::Time, "SyncInSeen", 62, 1, false, SignalScale::Raw, kNotMultiplexed, "", "A sync-in edge is nearest to this sample",
     kFlagValues},
    {FrameKind::Time, "Fault", 63, 1, false, SignalScale::Raw, kNotMultiplexed, "", "The device reports a fault", kFlagValues},
    {FrameKind::Info, "Crc", 0, 8, false, SignalScale::Raw, kNotMultiplexed, "", "CRC-8/SAE-J1850 over id low, id high, bytes 1-7", ""},
    {FrameKind::Info, "Counter", 8, 8, false, SignalScale::Raw, kNotMultiplexed, "", "INFO frame counter", ""},
    {FrameKind::Info, "Page", 16, 8, false, SignalScale::Raw, kMultiplexor, "", "INFO page", R"(0 "identity" 1 "ranges" 2 "config")"},
    {FrameKind::Info, "ProtocolVersion", 24, 8, false, SignalScale::Raw, 0, "", "Wire protocol version", ""},
    {FrameKind::Info, "ProfileId", 32, 8, false, SignalScale::Raw, 0, "", "Device profile (0 = custom)", kProfileIdValues},
    {FrameKind::Info, "OutputRate", 40, 16, false, SignalScale::Raw, 0, "Hz", "Sample rate", ""},
    {FrameKind::Info, "GyroRange", 24, 16, false, SignalScale::Raw, 1, "deg/s", "Gyro full scale (+-)", ""},
    {FrameKind::Info, "AccelRange", 40, 8, false, SignalScale::Raw, 1, "g", "Accelerometer full scale (+-), g = 9.80665 m/s^2", ""},
    {FrameKind::Info, "FirmwareMajor", 48, 8, false, SignalScale::Raw, 1, "", "Firmware version, major", ""},
    {FrameKind::Info, "FirmwareMinor", 56, 8, false, SignalScale::Raw, 1, "", "Firmware version, minor", ""},
    {FrameKind::Info, "ConfigHash", 24, 32, false, SignalScale::Raw, 2, "", "Hash of the emulator configuration", ""},
};

// Generic Intel-order signal extraction from a frame of `length` bytes (for tests and tools;
// the encoders do not use it). A signal spans at most 8 bytes from its first.
constexpr std::int64_t extract_signal(const std::uint8_t* data, std::size_t length, const SignalSpec& spec) {
  const std::size_t first_byte = spec.start_bit / 8U;
  const unsigned shift = spec.start_bit % 8U;
  std::uint64_t word = 0;
  for (std::size_t i = 0; i < 8 && first_byte + i < length; ++i) word |= static_cast<std::uint64_t>(data[first_byte + i]) << (8U * i);
  std::uint64_t raw = (word >> shift) & ((spec.bit_length == 64 ? 0ULL : (1ULL << spec.bit_length)) - 1ULL);
  if (spec.is_signed && (raw >> (spec.bit_length - 1U)) != 0) {
    return spec.bit_length == 64 ? static_cast<std::int64_t>(raw) : static_cast<std::int64_t>(raw) - (std::int64_t{1} << spec.bit_length);
  }
  return static_cast<std::int64_t>(raw);
}
constexpr std::int64_t extract_signal(const std::uint8_t* data, const SignalSpec& spec) { return extract_signal(data, 8, spec); }

}  // namespace vimu::protocol::classic
