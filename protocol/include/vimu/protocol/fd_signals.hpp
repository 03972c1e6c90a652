#pragma once
// The CAN FD (and serial) frames as a table of signals, like classic_signals.hpp for the
// classic ones: `vimu dbc` writes FD_SAMPLE and FD_INFO from it, and a unit test reads every
// signal generically from frames made by fd::encode_* and compares with the encoder's input.
// Byte offsets follow fd.hpp (little-endian = Intel order; start bit = byte * 8).
#include "vimu/protocol/classic_signals.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::protocol::fd {

using classic::kFlagValues;
using classic::kNotMultiplexed;
using classic::SignalScale;
using classic::SignalSpec;

inline constexpr std::string_view kCrcComment = "CRC-32C over id low, id high, bytes 4-end";

inline constexpr SignalSpec kSignals[] = {
    {FrameKind::FdSample, "Crc", kCrcByte * 8, 32, false, SignalScale::Raw, kNotMultiplexed, "", kCrcComment, ""},
    {FrameKind::FdSample, "Counter", kCounterByte * 8, 32, false, SignalScale::Raw, kNotMultiplexed, "", "Sample counter", ""},
    {FrameKind::FdSample, "SensorTime", kTimeByte * 8, 64, false, SignalScale::Nanoseconds, kNotMultiplexed, "s",
     "Sensor clock, nanoseconds", ""},
    {FrameKind::FdSample, "GyroX", (kGyroByte + 0) * 8, 32, true, SignalScale::GyroFdLsb, kNotMultiplexed, "rad/s", "Angular rate about x",
     ""},
    {FrameKind::FdSample, "GyroY", (kGyroByte + 4) * 8, 32, true, SignalScale::GyroFdLsb, kNotMultiplexed, "rad/s", "Angular rate about y",
     ""},
    {FrameKind::FdSample, "GyroZ", (kGyroByte + 8) * 8, 32, true, SignalScale::GyroFdLsb, kNotMultiplexed, "rad/s", "Angular rate about z",
     ""},
    {FrameKind::FdSample, "AccelX", (kAccelByte + 0) * 8, 32, true, SignalScale::AccelFdLsb, kNotMultiplexed, "m/s^2",
     "Specific force along x", ""},
    {FrameKind::FdSample, "AccelY", (kAccelByte + 4) * 8, 32, true, SignalScale::AccelFdLsb, kNotMultiplexed, "m/s^2",
     "Specific force along y", ""},
    {FrameKind::FdSample, "AccelZ", (kAccelByte + 8) * 8, 32, true, SignalScale::AccelFdLsb, kNotMultiplexed, "m/s^2",
     "Specific force along z", ""},
    {FrameKind::FdSample, "Temperature", kTemperatureByte * 8, 16, true, SignalScale::TemperatureFdLsb, kNotMultiplexed, "degC",
     "Die temperature", ""},
    {FrameKind::FdSample, "GyroSaturated", kStatusByte * 8 + 0, 1, false, SignalScale::Raw, kNotMultiplexed, "",
     "A gyro axis is at full scale", kFlagValues},
    {FrameKind::FdSample, "AccelSaturated", kStatusByte * 8 + 1, 1, false, SignalScale::Raw, kNotMultiplexed, "",
     "An accel axis is at full scale", kFlagValues},
    {FrameKind::FdSample, "SyncInSeen", kStatusByte * 8 + 2, 1, false, SignalScale::Raw, kNotMultiplexed, "",
     "A sync-in edge is nearest to this sample", kFlagValues},
    {FrameKind::FdSample, "Fault", kStatusByte * 8 + 3, 1, false, SignalScale::Raw, kNotMultiplexed, "", "The device reports a fault",
     kFlagValues},
    {FrameKind::FdInfo, "Crc", kCrcByte * 8, 32, false, SignalScale::Raw, kNotMultiplexed, "", kCrcComment, ""},
    {FrameKind::FdInfo, "Counter", kCounterByte * 8, 32, false, SignalScale::Raw, kNotMultiplexed, "", "INFO frame counter", ""},
    {FrameKind::FdInfo, "ConfigHash", kInfoConfigHashByte * 8, 32, false, SignalScale::Raw, kNotMultiplexed, "",
     "Hash of the emulator configuration", ""},
    {FrameKind::FdInfo, "OutputRate", kInfoRateByte * 8, 16, false, SignalScale::Raw, kNotMultiplexed, "Hz", "Sample rate", ""},
    {FrameKind::FdInfo, "GyroRange", kInfoGyroRangeByte * 8, 16, false, SignalScale::Raw, kNotMultiplexed, "deg/s", "Gyro full scale (+-)",
     ""},
    {FrameKind::FdInfo, "ProtocolVersion", kInfoProtocolByte * 8, 8, false, SignalScale::Raw, kNotMultiplexed, "", "Wire protocol version",
     ""},
    {FrameKind::FdInfo, "ProfileId", kInfoProfileByte * 8, 8, false, SignalScale::Raw, kNotMultiplexed, "", "Device profile (0 = custom)",
     classic::kProfileIdValues},
    {FrameKind::FdInfo, "AccelRange", kInfoAccelRangeByte * 8, 8, false, SignalScale::Raw, kNotMultiplexed, "g",
     "Accelerometer full scale (+-), g = 9.80665 m/s^2", ""},
    {FrameKind::FdInfo, "FirmwareMajor", kInfoFirmwareMajorByte * 8, 8, false, SignalScale::Raw, kNotMultiplexed, "",
     "Firmware version, major", ""},
    {FrameKind::FdInfo, "FirmwareMinor", kInfoFirmwareMinorByte * 8, 8, false, SignalScale::Raw, kNotMultiplexed, "",
     "Firmware version, minor", ""},
};

constexpr std::uint8_t frame_length(FrameKind kind) { return kind == FrameKind::FdSample ? kSampleLength : kInfoLength; }

}  // namespace vimu::protocol::fd
