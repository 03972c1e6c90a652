#pragma once
// The streams the stream-guard tests feed host::BusDecoder: numbered samples, their INFO, frames
// re-sealed as a chance CRC pass looks, and a harness that checks after every test that each
// frame got exactly one verdict.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <random>
#include <vector>

#include "vimu/host/bus_decoder.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::stream_test {

using protocol::CanFrame;
using protocol::FrameFormat;
using protocol::FrameVerdict;
using protocol::SampleRecord;

constexpr std::uint16_t kBase = protocol::kDefaultBusBaseId;
constexpr std::uint32_t kRateHz = 200;
constexpr std::uint64_t kPeriodNs = 1000000000ULL / kRateHz;

inline SampleRecord sample_number(std::uint32_t k, std::uint64_t time_offset_ns = 0) {
  SampleRecord s;
  s.counter = k;
  s.sensor_time_ns = static_cast<std::uint64_t>(k) * kPeriodNs + time_offset_ns;
  for (std::size_t i = 0; i < 3; ++i) {
    // Smooth values (a slow sine-like walk), so that value checks have a typical step.
    s.gyro_fs_q31[i] = static_cast<std::int32_t>((static_cast<std::int64_t>((k * 37U + i * 1000U) % 2000U) - 1000) << 16);
    s.accel_fs_q31[i] = static_cast<std::int32_t>((static_cast<std::int64_t>((k * 23U + i * 700U) % 3000U) - 1500) << 16);
  }
  s.temperature_degc_q8 = static_cast<std::int16_t>(25 * 256 + static_cast<int>(k % 64) * 16);
  s.status = static_cast<std::uint8_t>(k % 2 == 0 ? 0 : protocol::kStatusSyncInSeen);
  return s;
}

inline protocol::DeviceInfo info_for(std::uint32_t config_hash = 7) {
  protocol::DeviceInfo info;
  info.output_rate_hz = kRateHz;
  info.gyro_full_scale_dps = 2000;
  info.accel_full_scale_g = 8;
  info.config_hash = config_hash;
  return info;
}

inline void reseal_classic(CanFrame& f) { f.data[protocol::classic::kCrcByte] = protocol::classic::frame_crc(f.id, f.data.data()); }
// A corruption that also passes the sample check (1 in 65,536 of those that pass the CRC-8).
inline void reseal_sample_check(std::vector<CanFrame>& f) {
  const std::uint16_t check = protocol::classic::sample_crc(f[0].data.data(), f[1].data.data(), f[2]);
  f[2].data[0] = static_cast<std::uint8_t>(check & 0xFFU);
  f[2].data[1] = static_cast<std::uint8_t>(check >> 8U);
}

struct Harness {
  explicit Harness(FrameFormat encoding) : format(encoding) {
    host::BusDecoder::Options options;
    options.fallback_info = info_for();
    decoder = std::make_unique<host::BusDecoder>(options, [this](const host::DecodedSample& s) { out.push_back(s); });
  }
  ~Harness() {
    // The accounting rule: after finish, every non-foreign frame has exactly one verdict.
    decoder->finish();
    EXPECT_EQ(counters().total_frames() + decoder->foreign_frames(), pushed) << "frames without exactly one verdict";
  }
  FrameFormat format;
  std::unique_ptr<host::BusDecoder> decoder;
  std::vector<host::DecodedSample> out;
  std::vector<FrameVerdict> verdicts;
  std::uint64_t pushed = 0;

  void push(const CanFrame& frame) {
    ++pushed;
    verdicts.push_back(decoder->push(frame, 0));
  }
  std::vector<CanFrame> frames_of(const SampleRecord& s, std::uint8_t node = 0) const {
    if (format == FrameFormat::Classic) {
      protocol::classic::SampleFrames frames;
      protocol::classic::encode_sample(s, kBase, node, frames);
      return {frames.begin(), frames.end()};
    }
    CanFrame f;
    protocol::fd::encode_sample(s, kBase, node, f);
    return {f};
  }
  void push_sample(const SampleRecord& s) {
    for (const auto& f : frames_of(s)) push(f);
  }
  void push_sample(std::uint32_t k) { push_sample(sample_number(k)); }
  void push_info(const protocol::DeviceInfo& info, std::uint32_t counter) {
    if (format == FrameFormat::Classic) {
      for (std::uint8_t page = 0; page < 3; ++page) {
        CanFrame frame;
        protocol::classic::encode_info_page(info, page, static_cast<std::uint8_t>(counter + page), kBase, 0, frame);
        push(frame);
      }
      return;
    }
    CanFrame frame;
    protocol::fd::encode_info(info, counter, kBase, 0, frame);
    push(frame);
  }
  void finish() { decoder->finish(); }  // NOLINT(readability-make-member-function-const): changes the decoder it owns
  const protocol::ReceiverCounters& counters() const {
    return format == FrameFormat::Classic ? decoder->classic_counters(0) : decoder->fd_counters(0);
  }
  const host::stream::StreamGuard& guard() const { return decoder->guard(0, format); }
  std::uint64_t frames(FrameVerdict v) const { return counters().frames_with(v); }
  std::uint64_t frames_per_sample() const { return format == FrameFormat::Classic ? 3U : 1U; }
  bool delivered_exactly(const std::vector<std::uint32_t>& numbers, std::uint64_t offset_ns = 0) const {
    if (out.size() != numbers.size()) return false;
    for (std::size_t i = 0; i < numbers.size(); ++i) {
      SampleRecord expected = sample_number(numbers[i], offset_ns);
      if (format == FrameFormat::Classic) {
        if (out[i].raw.counter != (numbers[i] & 0xFFU)) return false;
        for (std::size_t a = 0; a < 3; ++a) {
          if (out[i].raw.gyro_fs_q31[a] != expected.gyro_fs_q31[a] || out[i].raw.accel_fs_q31[a] != expected.accel_fs_q31[a]) return false;
        }
      } else if (!(out[i].raw == expected)) {
        return false;
      }
    }
    return true;
  }
};

class BothEncodings : public ::testing::TestWithParam<protocol::FrameFormat> {};

}  // namespace vimu::stream_test
