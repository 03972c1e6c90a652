// The DBC signal table against the encoder, the bus-load formulas against hand counts,
// and the SI conversion against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vimu/host/units.hpp"
#include "vimu/protocol/bus_load.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/classic_signals.hpp"
#include "vimu/protocol/fd.hpp"
#include "vimu/protocol/fd_signals.hpp"

namespace vimu {
namespace {

using protocol::FrameKind;

// Each signal in the table, read generically from encoded frames, equals the encoder input.
TEST(SignalTable, MatchesEncoderForRandomSamples) {
  std::mt19937 rng(99);  // 32-bit engine: draws are uint_fast32_t
  for (int trial = 0; trial < 500; ++trial) {
    protocol::SampleRecord s;
    s.counter = static_cast<std::uint32_t>(rng());
    s.sensor_time_ns = (static_cast<std::uint64_t>(rng()) << 20) + rng();
    for (std::size_t i = 0; i < 3; ++i) {
      s.gyro_fs_q31[i] = static_cast<std::int32_t>(rng() & 0xFFFF0000U);  // exactly representable in 16 bits
      s.accel_fs_q31[i] = static_cast<std::int32_t>(rng() & 0xFFFF0000U);
    }
    s.temperature_degc_q8 = static_cast<std::int16_t>((static_cast<int>(rng() % 4096) - 2048) * 16);
    s.status = static_cast<std::uint8_t>(rng() % 16);
    protocol::classic::SampleFrames frames;
    protocol::classic::encode_sample(s, 0x100, 0, frames);
    std::size_t checked = 0;
    for (const auto& spec : protocol::classic::kSignals) {
      if (spec.kind == FrameKind::Info) continue;
      const auto& frame = frames[static_cast<std::size_t>(spec.kind)];
      const std::int64_t value = protocol::classic::extract_signal(frame.data.data(), spec);
      const std::string name(spec.name);
      std::int64_t expected = 0;
      if (name == "Crc")
        expected = frame.data[0];
      else if (name == "SampleCrc")
        expected = protocol::classic::sample_crc(frames[0].data.data(), frames[1].data.data(), frames[2]);
      else if (name == "Counter")
        expected = s.counter & 0xFF;
      else if (name == "GyroX")
        expected = s.gyro_fs_q31[0] >> 16;
      else if (name == "GyroY")
        expected = s.gyro_fs_q31[1] >> 16;
      else if (name == "GyroZ")
        expected = s.gyro_fs_q31[2] >> 16;
      else if (name == "AccelX")
        expected = s.accel_fs_q31[0] >> 16;
      else if (name == "AccelY")
        expected = s.accel_fs_q31[1] >> 16;
      else if (name == "AccelZ")
        expected = s.accel_fs_q31[2] >> 16;
      else if (name == "SensorTime")
        expected = static_cast<std::uint32_t>(s.sensor_time_ns / 1000);
      else if (name == "Temperature")
        expected = s.temperature_degc_q8 / 16;
      else if (name == "GyroSaturated")
        expected = (s.status >> 0) & 1;
      else if (name == "AccelSaturated")
        expected = (s.status >> 1) & 1;
      else if (name == "SyncInSeen")
        expected = (s.status >> 2) & 1;
      else if (name == "Fault")
        expected = (s.status >> 3) & 1;
      else
        FAIL() << "signal without a check: " << name;
      EXPECT_EQ(value, expected) << name;
      ++checked;
    }
    EXPECT_EQ(checked, 17U);
  }
}

TEST(SignalTable, InfoSignalsMatchEncoder) {
  protocol::DeviceInfo info{1, 4, 400, 2000, 24, 7, 9, 0xA1B2C3D4U};
  for (std::uint8_t page = 0; page < 3; ++page) {
    protocol::CanFrame frame;
    protocol::classic::encode_info_page(info, page, 33, 0x100, 0, frame);
    for (const auto& spec : protocol::classic::kSignals) {
      if (spec.kind != FrameKind::Info || (spec.mux_page >= 0 && spec.mux_page != page)) continue;
      const std::int64_t value = protocol::classic::extract_signal(frame.data.data(), spec);
      const std::string name(spec.name);
      if (name == "Page")
        EXPECT_EQ(value, page);
      else if (name == "Counter")
        EXPECT_EQ(value, 33);
      else if (name == "Crc")
        EXPECT_EQ(value, frame.data[0]);
      else if (name == "ProtocolVersion")
        EXPECT_EQ(value, 1);
      else if (name == "ProfileId")
        EXPECT_EQ(value, 4);
      else if (name == "OutputRate")
        EXPECT_EQ(value, 400);
      else if (name == "GyroRange")
        EXPECT_EQ(value, 2000);
      else if (name == "AccelRange")
        EXPECT_EQ(value, 24);
      else if (name == "FirmwareMajor")
        EXPECT_EQ(value, 7);
      else if (name == "FirmwareMinor")
        EXPECT_EQ(value, 9);
      else if (name == "ConfigHash")
        EXPECT_EQ(value, 0xA1B2C3D4LL);
      else
        FAIL() << "signal without a check: " << name;
    }
  }
}

TEST(SignalTable, SignalsDoNotOverlapWithinAFrameOrPage) {
  for (std::uint8_t kind = 0; kind < 4; ++kind) {
    for (int page = -1; page < 3; ++page) {
      std::uint64_t used = 0;
      for (const auto& spec : protocol::classic::kSignals) {
        if (static_cast<std::uint8_t>(spec.kind) != kind) continue;
        if (spec.mux_page >= 0 && spec.mux_page != page) continue;
        const std::uint64_t mask = (spec.bit_length == 64 ? ~0ULL : ((1ULL << spec.bit_length) - 1)) << spec.start_bit;
        EXPECT_EQ(used & mask, 0U) << spec.name;
        used |= mask;
      }
    }
  }
}

// The FD table read generically from fd::encode_* frames equals the encoder input (the DBC
// describes FD_SAMPLE and FD_INFO from this table).
TEST(SignalTable, FdSignalsMatchEncoder) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    protocol::SampleRecord s;
    s.counter = static_cast<std::uint32_t>(rng());
    s.sensor_time_ns = rng();
    for (std::size_t i = 0; i < 3; ++i) {
      s.gyro_fs_q31[i] = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng()));
      s.accel_fs_q31[i] = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng()));
    }
    s.temperature_degc_q8 = static_cast<std::int16_t>(static_cast<std::uint16_t>(rng()));
    s.status = static_cast<std::uint8_t>(rng() % 16);
    protocol::CanFrame frame;
    protocol::fd::encode_sample(s, 0x100, 2, frame);
    std::size_t checked = 0;
    for (const auto& spec : protocol::fd::kSignals) {
      if (spec.kind != FrameKind::FdSample) continue;
      const std::int64_t value = protocol::classic::extract_signal(frame.data.data(), frame.length, spec);
      const std::string name(spec.name);
      std::int64_t expected = 0;
      if (name == "Crc")
        expected = protocol::fd::frame_crc(frame.id, frame.data.data(), frame.length);
      else if (name == "Counter")
        expected = s.counter;
      else if (name == "SensorTime")
        expected = static_cast<std::int64_t>(s.sensor_time_ns);
      else if (name == "GyroX")
        expected = s.gyro_fs_q31[0];
      else if (name == "GyroY")
        expected = s.gyro_fs_q31[1];
      else if (name == "GyroZ")
        expected = s.gyro_fs_q31[2];
      else if (name == "AccelX")
        expected = s.accel_fs_q31[0];
      else if (name == "AccelY")
        expected = s.accel_fs_q31[1];
      else if (name == "AccelZ")
        expected = s.accel_fs_q31[2];
      else if (name == "Temperature")
        expected = s.temperature_degc_q8;
      else if (name == "GyroSaturated")
        expected = (s.status >> 0) & 1;
      else if (name == "AccelSaturated")
        expected = (s.status >> 1) & 1;
      else if (name == "SyncInSeen")
        expected = (s.status >> 2) & 1;
      else if (name == "Fault")
        expected = (s.status >> 3) & 1;
      else
        FAIL() << "signal without a check: " << name;
      EXPECT_EQ(value, expected) << name;
      ++checked;
    }
    EXPECT_EQ(checked, 14U);
  }
}

TEST(SignalTable, FdInfoSignalsMatchEncoder) {
  const protocol::DeviceInfo info{1, 4, 400, 2000, 24, 7, 9, 0xA1B2C3D4U};
  protocol::CanFrame frame;
  protocol::fd::encode_info(info, 77, 0x100, 2, frame);
  std::size_t checked = 0;
  for (const auto& spec : protocol::fd::kSignals) {
    if (spec.kind != FrameKind::FdInfo) continue;
    const std::int64_t value = protocol::classic::extract_signal(frame.data.data(), frame.length, spec);
    const std::string name(spec.name);
    if (name == "Crc")
      EXPECT_EQ(value, protocol::fd::frame_crc(frame.id, frame.data.data(), frame.length));
    else if (name == "Counter")
      EXPECT_EQ(value, 77);
    else if (name == "ConfigHash")
      EXPECT_EQ(value, 0xA1B2C3D4LL);
    else if (name == "OutputRate")
      EXPECT_EQ(value, 400);
    else if (name == "GyroRange")
      EXPECT_EQ(value, 2000);
    else if (name == "ProtocolVersion")
      EXPECT_EQ(value, 1);
    else if (name == "ProfileId")
      EXPECT_EQ(value, 4);
    else if (name == "AccelRange")
      EXPECT_EQ(value, 24);
    else if (name == "FirmwareMajor")
      EXPECT_EQ(value, 7);
    else if (name == "FirmwareMinor")
      EXPECT_EQ(value, 9);
    else
      FAIL() << "signal without a check: " << name;
    ++checked;
  }
  EXPECT_EQ(checked, 10U);
}

TEST(BusLoad, HandCountedFrames) {
  using namespace protocol::bus_load;
  // 200 Hz x 3 frames + 3 INFO frames of 111 bits at 500 kbit/s = 603 * 222 us = 133866 us/s.
  EXPECT_EQ(classic_load_ppm(200, 500000, Stuffing::None), 133866U);
  EXPECT_EQ(classic_frame_bits(0, Stuffing::None), 47U);
  // CAN FD 48 bytes: 29 nominal bits; data phase 1+4+384+4+21+7+1 = 422 bits.
  EXPECT_EQ(fd_frame_bits(48, Stuffing::None).nominal, 29U);
  EXPECT_EQ(fd_frame_bits(48, Stuffing::None).data, 422U);
  EXPECT_EQ(fd_frame_bits(16, Stuffing::None).data, 1U + 4 + 128 + 4 + 17 + 6 + 1);
  // Serial: 2 id + 48 data bytes, +1 COBS code byte, +1 delimiter = 52 bytes = 520 bits.
  EXPECT_EQ(serial_packet_bytes(48), 52U);
  EXPECT_EQ(serial_load_ppm(200, 1000000), (200U * 520U + 280U));
}

TEST(Units, FullScaleMapsToRange) {
  protocol::DeviceInfo info;
  info.gyro_full_scale_dps = 2000;
  info.accel_full_scale_g = 8;
  protocol::SampleRecord s;
  s.gyro_fs_q31 = {1 << 30, -(1 << 30), 0};
  s.accel_fs_q31 = {INT32_MIN, 0, 1 << 29};
  s.temperature_degc_q8 = -(40 * 256 + 128);
  s.sensor_time_ns = 1500000000ULL;
  const auto si = host::to_si(s, info);
  EXPECT_DOUBLE_EQ(si.gyro_rad_s.x(), 1000.0 * M_PI / 180.0);
  EXPECT_DOUBLE_EQ(si.gyro_rad_s.y(), -1000.0 * M_PI / 180.0);
  EXPECT_DOUBLE_EQ(si.accel_m_s2.x(), -8 * 9.80665);
  EXPECT_DOUBLE_EQ(si.accel_m_s2.z(), 2 * 9.80665);
  EXPECT_DOUBLE_EQ(si.temperature_degc, -40.5);
  EXPECT_DOUBLE_EQ(si.sensor_time_s, 1.5);
  EXPECT_DOUBLE_EQ(host::gyro_lsb_rad_s(info, 16), 2000.0 * M_PI / 180.0 / 32768.0);
}

}  // namespace
}  // namespace vimu
