// Assembly and the stream guard (protocol/*_assembler, host/stream/stream_guard) through
// host::BusDecoder: the classification of every kind of frame fault, restarts, resyncs,
// frames whose CRC passes by chance (re-sealed here, as a chance pass looks), and the
// accounting rule that every frame gets exactly one verdict (checked after every test).
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <random>
#include <vector>

#include "vimu/host/bus_decoder.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu {
namespace {

using protocol::CanFrame;
using protocol::FrameFormat;
using protocol::FrameVerdict;
using protocol::SampleRecord;

constexpr std::uint16_t kBase = protocol::kDefaultBusBaseId;
constexpr std::uint32_t kRateHz = 200;
constexpr std::uint64_t kPeriodNs = 1000000000ULL / kRateHz;

SampleRecord sample_number(std::uint32_t k, std::uint64_t time_offset_ns = 0) {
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

protocol::DeviceInfo info_for(std::uint32_t config_hash = 7) {
  protocol::DeviceInfo info;
  info.output_rate_hz = kRateHz;
  info.gyro_full_scale_dps = 2000;
  info.accel_full_scale_g = 8;
  info.config_hash = config_hash;
  return info;
}

void reseal_classic(CanFrame& f) { f.data[protocol::classic::kCrcByte] = protocol::classic::frame_crc(f.id, f.data.data()); }
// A corruption that also passes the sample check (1 in 65,536 of those that pass the CRC-8).
void reseal_sample_check(std::vector<CanFrame>& f) {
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
  void finish() { decoder->finish(); }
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

class BothEncodings : public ::testing::TestWithParam<FrameFormat> {};
INSTANTIATE_TEST_SUITE_P(Stream, BothEncodings, ::testing::Values(FrameFormat::Classic, FrameFormat::Fd),
                         [](const auto& param) { return param.param == FrameFormat::Classic ? "Classic" : "Fd"; });

TEST_P(BothEncodings, InOrderStreamAcrossCounterAndTimeWraps) {
  Harness h(GetParam());
  // Start 60 ms before the classic 2^32 us wrap: sensor times must come out unwrapped.
  const std::uint64_t offset = (std::uint64_t{1} << 32U) * 1000U - 60'000'000ULL;
  for (std::uint32_t k = 0; k < 700; ++k) h.push_sample(sample_number(k, offset));
  h.finish();
  ASSERT_EQ(h.out.size(), 700U);
  for (std::uint32_t k = 0; k < 700; ++k) {
    EXPECT_EQ(h.out[k].sensor_time_ns, static_cast<std::int64_t>(offset + k * kPeriodNs)) << k;
  }
  EXPECT_EQ(h.frames(FrameVerdict::Accepted), 700U * h.frames_per_sample());
  EXPECT_EQ(h.counters().samples_lost + h.counters().samples_incomplete + h.counters().startup_partial, 0U);
}

TEST_P(BothEncodings, WholeSamplesMissingAreLostAndLongGapsMeasuredByTime) {
  Harness h(GetParam());
  for (std::uint32_t k = 0; k < 20; ++k) {
    if (k < 5 || k > 7) h.push_sample(k);
  }
  for (std::uint32_t k = 320; k < 330; ++k) h.push_sample(k);  // 300 lost: classic's counter moved by 44 mod 256
  for (std::uint32_t k = 530; k < 540; ++k) h.push_sample(k);  // 200 lost: looks "backward" to an 8-bit counter
  h.finish();
  EXPECT_EQ(h.out.size(), 37U);
  EXPECT_EQ(h.counters().samples_lost, 3U + 300U + 200U);
  EXPECT_EQ(h.counters().resyncs + h.counters().restarts, 0U);
}

TEST(ClassicStream, MissingFrameMakesIncompleteSample) {
  Harness h(FrameFormat::Classic);
  for (std::uint32_t k = 0; k < 10; ++k) {
    auto f = h.frames_of(sample_number(k));
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(k == 5 && i == 0)) h.push(f[i]);
    }
  }
  h.finish();
  EXPECT_EQ(h.out.size(), 9U);
  EXPECT_EQ(h.counters().samples_incomplete, 1U);
  EXPECT_EQ(h.counters().samples_lost, 0U);
  for (const auto& s : h.out) EXPECT_NE(s.raw.counter, 5U);
}

TEST_P(BothEncodings, DuplicateFramesAreCountedAndIgnored) {
  Harness h(GetParam());
  for (std::uint32_t k = 0; k < 10; ++k) {
    auto f = h.frames_of(sample_number(k));
    for (const auto& frame : f) h.push(frame);
    if (k == 4 || k == 6) h.push(f.back());
  }
  h.finish();
  EXPECT_EQ(h.out.size(), 10U);
  EXPECT_EQ(h.frames(FrameVerdict::Duplicate), 2U);
}

TEST_P(BothEncodings, FrozenCounterIsStale) {
  Harness h(GetParam());
  for (std::uint32_t k = 0; k < 5; ++k) h.push_sample(k);
  for (std::uint32_t k = 5; k < 8; ++k) {  // the counter sticks at 4 while the data moves on
    SampleRecord s = sample_number(k);
    s.counter = 4;
    h.push_sample(s);
  }
  for (std::uint32_t k = 8; k < 12; ++k) h.push_sample(k);
  h.finish();
  EXPECT_EQ(h.frames(FrameVerdict::Stale), 3U * h.frames_per_sample());
  EXPECT_EQ(h.out.size(), 9U);
  EXPECT_EQ(h.counters().samples_lost, 3U);  // 5, 6, 7 never arrived with their own counter
}

TEST_P(BothEncodings, LateSampleIsReorderedNotARestart) {
  Harness h(GetParam());
  for (std::uint32_t k = 0; k < 5; ++k) h.push_sample(k);
  h.push_sample(6);
  h.push_sample(5);  // arrives after 6
  for (std::uint32_t k = 7; k < 10; ++k) h.push_sample(k);
  h.finish();
  EXPECT_EQ(h.frames(FrameVerdict::Reordered), h.frames_per_sample());
  EXPECT_EQ(h.counters().samples_lost, 1U);
  EXPECT_EQ(h.counters().restarts, 0U);
  EXPECT_TRUE(h.delivered_exactly({0, 1, 2, 3, 4, 6, 7, 8, 9}));
}

TEST(ClassicStream, InterleavedGroupsStillComplete) {
  // Two transmit mailboxes: RATE of sample 1 wins arbitration over TIME of sample 0.
  Harness h(FrameFormat::Classic);
  for (std::uint32_t k = 0; k < 4; ++k) h.push_sample(k);
  auto a = h.frames_of(sample_number(4));
  auto b = h.frames_of(sample_number(5));
  for (const CanFrame* f : {&a[0], &a[1], &b[0], &a[2], &b[1], &b[2]}) h.push(*f);
  h.finish();
  EXPECT_TRUE(h.delivered_exactly({0, 1, 2, 3, 4, 5}));
}

TEST_P(BothEncodings, OtherNodesFrameOnOurIdIsMisrouted) {
  Harness h(GetParam());
  h.push_sample(0);
  auto other = h.frames_of(sample_number(1), 3);
  CanFrame misrouted = other[0];
  misrouted.id = other[0].id - 3U * protocol::kIdsPerNode;
  h.push(misrouted);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::Misrouted);
}

TEST(ClassicStream, StartingMidSampleIsNotAnError) {
  Harness h(FrameFormat::Classic);
  auto first = h.frames_of(sample_number(0));
  h.push(first[1]);
  h.push(first[2]);
  for (std::uint32_t k = 1; k < 5; ++k) h.push_sample(k);
  h.finish();
  EXPECT_EQ(h.counters().startup_partial, 1U);
  EXPECT_EQ(h.counters().samples_incomplete, 0U);
  EXPECT_EQ(h.out.size(), 4U);
}

TEST(ClassicStream, FinishClosesOpenGroups) {
  Harness h(FrameFormat::Classic);
  for (std::uint32_t k = 0; k < 4; ++k) h.push_sample(k);
  h.push(h.frames_of(sample_number(4))[0]);
  h.finish();
  EXPECT_EQ(h.counters().samples_incomplete, 1U);
}

TEST(ClassicStream, BadLengthFormatAndForeign) {
  Harness h(FrameFormat::Classic);
  auto f = h.frames_of(sample_number(0));
  CanFrame shortened = f[0];
  shortened.length = 7;
  h.push(shortened);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::BadLength);
  CanFrame as_fd = f[1];
  as_fd.format = FrameFormat::Fd;
  h.push(as_fd);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::BadLength);
  CanFrame foreign = f[0];
  foreign.id = 0x050;
  h.push(foreign);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::Foreign);
  CanFrame extended = f[0];
  extended.extended = true;
  h.push(extended);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::Foreign);
}

TEST(ClassicStream, InfoPageOutOfRangeIsBadLayout) {
  Harness h(FrameFormat::Classic);
  CanFrame frame;
  frame.id = protocol::frame_id(kBase, 0, protocol::FrameKind::Info);
  frame.length = 8;
  frame.data[2] = 3;  // no page 3
  reseal_classic(frame);
  h.push(frame);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::BadLayout);
}

TEST_P(BothEncodings, InfoIsAdoptedAndARepeatIsDuplicate) {
  Harness h(GetParam());
  protocol::DeviceInfo info = info_for();
  info.accel_full_scale_g = 16;
  h.push_info(info, 10);
  ASSERT_NE(h.guard().info(), nullptr);
  EXPECT_EQ(*h.guard().info(), info);
  h.push(h.frames_of(sample_number(0)).size() == 1 ? [&] {
    CanFrame f;
    protocol::fd::encode_info(info, 10, kBase, 0, f);
    return f;
  }() : [&] {
    CanFrame f;
    protocol::classic::encode_info_page(info, 2, 12, kBase, 0, f);
    return f;
  }());
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::Duplicate);
  h.push_sample(0);
  h.push_sample(1);
  h.push_sample(2);
  h.finish();
  ASSERT_EQ(h.out.size(), 3U);
  EXPECT_DOUBLE_EQ(h.out[0].si.accel_m_s2.x(), h.out[0].raw.accel_fs_q31[0] / 2147483648.0 * 16 * 9.80665);
}

TEST_P(BothEncodings, RestartKeepsEverySampleOfBothRuns) {
  // The issue-12 case: an IMU that rebooted (counter and sensor time from zero, a new INFO).
  Harness h(GetParam());
  h.push_info(info_for(1), 0);
  for (std::uint32_t k = 0; k < 2000; ++k) h.push_sample(k);
  h.push_info(info_for(2), 0);
  for (std::uint32_t k = 0; k < 1000; ++k) h.push_sample(sample_number(k, 3'000'000));
  h.finish();
  ASSERT_EQ(h.out.size(), 3000U);
  EXPECT_EQ(h.counters().restarts, 1U);
  EXPECT_EQ(h.frames(FrameVerdict::Reordered), 0U);
  EXPECT_EQ(h.counters().info_changes, 1U);
  EXPECT_EQ(h.guard().info()->config_hash, 2U);
  for (std::size_t i = 0; i < 3000; ++i) {
    EXPECT_EQ(h.out[i].epoch, i < 2000 ? 0U : 1U);
    if (i > 0 && h.out[i].epoch == h.out[i - 1].epoch) {
      EXPECT_GT(h.out[i].sensor_time_ns, h.out[i - 1].sensor_time_ns);
    }
  }
  EXPECT_EQ(h.out[2000].sensor_time_ns, 3'000'000);
}

TEST_P(BothEncodings, RestartWithTheSameInfoAndNoInfoFrameAtAll) {
  Harness h(GetParam());
  for (std::uint32_t k = 0; k < 50; ++k) h.push_sample(k);
  for (std::uint32_t k = 0; k < 50; ++k) h.push_sample(k);
  h.finish();
  EXPECT_EQ(h.out.size(), 100U);
  EXPECT_EQ(h.counters().restarts, 1U);
}

TEST(FdStream, InconsistentForwardJumpIsAResync) {
  Harness h(FrameFormat::Fd);
  for (std::uint32_t k = 0; k < 20; ++k) h.push_sample(k);
  for (std::uint32_t k = 1000; k < 1010; ++k) {  // counter +980, sensor time +10 s: they disagree
    SampleRecord s = sample_number(k);
    s.sensor_time_ns += 10'000'000'000ULL;
    h.push_sample(s);
  }
  h.finish();
  EXPECT_EQ(h.out.size(), 30U);
  EXPECT_EQ(h.counters().resyncs, 1U);
  EXPECT_EQ(h.counters().restarts, 0U);
}

// A frame whose corruption kept the CRC valid, at each of the places it can hurt.
TEST(ClassicStream, CorruptedCounterThatPassesTheCrcMovesNothing) {
  for (int shift : {1, 2, 37, 200, -1}) {
    Harness h(FrameFormat::Classic);
    for (std::uint32_t k = 0; k < 100; ++k) {
      auto f = h.frames_of(sample_number(k));
      if (k == 50) {
        f[0].data[protocol::classic::kCounterByte] = static_cast<std::uint8_t>(f[0].data[1] + shift);
        f[0].data[2] ^= 0x55;  // and its values
        reseal_classic(f[0]);
      }
      for (const auto& frame : f) h.push(frame);
    }
    h.finish();
    std::vector<std::uint32_t> expected;
    for (std::uint32_t k = 0; k < 100; ++k) {
      if (k != 50) expected.push_back(k);
    }
    EXPECT_TRUE(h.delivered_exactly(expected)) << "shift " << shift << ": " << h.out.size() << " delivered";
    EXPECT_EQ(h.counters().samples_incomplete + h.counters().samples_lost, 1U) << shift;
    EXPECT_EQ(h.frames(FrameVerdict::Implausible) + h.frames(FrameVerdict::Stale), 1U) << shift;
  }
}

TEST_P(BothEncodings, CorruptedTimeThatPassesTheCrcIsImplausible) {
  Harness h(GetParam());
  for (std::uint32_t k = 0; k < 100; ++k) {
    SampleRecord s = sample_number(k);
    if (k == 40) s.sensor_time_ns += 805'000'000'000ULL;  // the jump the issue measured
    if (k == 60) s.sensor_time_ns += 1'000'000;           // 1 ms: a fifth of a period
    h.push_sample(s);
  }
  h.finish();
  EXPECT_EQ(h.out.size(), 98U);
  EXPECT_EQ(h.guard().implausible_reasons()[0], h.frames_per_sample() * 2U);  // sequence: neither follows the chain
  for (std::size_t i = 1; i < h.out.size(); ++i) EXPECT_LT(h.out[i].sensor_time_ns - h.out[i - 1].sensor_time_ns, 11'000'000);
}

TEST_P(BothEncodings, ImpossibleTemperatureAndSaturationFlagWithoutFullScaleAreImplausible) {
  Harness h(GetParam());
  for (std::uint32_t k = 0; k < 30; ++k) {
    SampleRecord s = sample_number(k);
    if (k == 10) s.temperature_degc_q8 = -90 * 256;
    if (k == 20) s.status = protocol::kStatusGyroSaturated;
    h.push_sample(s);
  }
  h.finish();
  EXPECT_EQ(h.out.size(), 28U);
  EXPECT_EQ(h.guard().implausible_reasons()[static_cast<std::size_t>(host::stream::ImplausibleReason::Temperature)], 1U);
  EXPECT_EQ(h.guard().implausible_reasons()[static_cast<std::size_t>(host::stream::ImplausibleReason::Flags)], 1U);
}

// Values that passed the CRC by chance: checked only while the link shows CRC failures.
TEST(ClassicStream, ValueJumpIsRejectedOnACorruptLinkAndAcceptedOnACleanOne) {
  for (bool corrupt_link : {true, false}) {
    Harness h(FrameFormat::Classic);
    for (std::uint32_t k = 0; k < 300; ++k) {
      auto f = h.frames_of(sample_number(k));
      if (corrupt_link && k == 100) {
        CanFrame broken = f[1];
        broken.data[3] ^= 0x10;  // CRC not resealed: a corruption the CRC catches
        h.push(broken);
      }
      if (k == 200) {
        f[0].data[3] ^= 0x40;  // gyro x jumps by 2^14 LSB, CRC and sample check re-sealed: a chance pass
        reseal_classic(f[0]);
        reseal_sample_check(f);
      }
      for (const auto& frame : f) {
        if (!(corrupt_link && k == 100 && frame.id == f[1].id)) h.push(frame);
      }
    }
    h.finish();
    const bool delivered_200 = std::any_of(h.out.begin(), h.out.end(), [](const auto& s) {
      return s.raw.counter == 200U && s.raw.gyro_fs_q31[0] != sample_number(200).gyro_fs_q31[0];
    });
    EXPECT_EQ(delivered_200, !corrupt_link) << corrupt_link;
    EXPECT_EQ(h.out.size(), corrupt_link ? 298U : 300U);
  }
}

// A temperature that passed every check by chance (TIME's sample check resealed): a 32 degC
// step in one period is held and dropped on a corrupt link; a real step (the next samples agree)
// is kept.
TEST(ClassicStream, TemperatureJumpIsRejectedAndARealStepKept) {
  for (bool real_step : {false, true}) {
    Harness h(FrameFormat::Classic);
    for (std::uint32_t k = 0; k < 300; ++k) {
      SampleRecord s = sample_number(k);
      s.temperature_degc_q8 = 25 * 256;
      if (k == 200 || (real_step && k > 200)) s.temperature_degc_q8 = 57 * 256;
      auto f = h.frames_of(s);
      if (k == 100) {
        CanFrame broken = f[1];
        broken.data[3] ^= 0x10;  // a corruption the CRC catches: the link is a corrupt one
        h.push(broken);
        f.erase(f.begin() + 1);
        for (const auto& frame : f) h.push(frame);
        continue;
      }
      for (const auto& frame : f) h.push(frame);
    }
    h.finish();
    const bool hot_200 = std::any_of(h.out.begin(), h.out.end(),
                                     [](const auto& d) { return d.raw.counter == 200U && d.raw.temperature_degc_q8 == 57 * 256; });
    EXPECT_EQ(hot_200, real_step) << real_step;
    EXPECT_EQ(h.out.size(), real_step ? 299U : 298U) << real_step;
  }
}

TEST(ClassicStream, LevelChangeOnACorruptLinkIsKept) {
  Harness h(FrameFormat::Classic);
  for (std::uint32_t k = 0; k < 300; ++k) {
    SampleRecord s = sample_number(k);
    if (k >= 200) s.accel_fs_q31[2] += 8000 << 16;  // a real step that stays (a shock that changes the level)
    auto f = h.frames_of(s);
    if (k == 100) {
      CanFrame broken = f[1];
      broken.data[4] ^= 1;
      h.push(broken);  // the link shows a CRC failure
    }
    for (const auto& frame : f) h.push(frame);
  }
  h.finish();
  EXPECT_EQ(h.out.size(), 300U);
  EXPECT_EQ(h.frames(FrameVerdict::Implausible), 0U);
}

TEST(ClassicStream, CorruptedInfoPageDoesNotChangeTheScales) {
  Harness h(FrameFormat::Classic);
  h.push_info(info_for(), 0);
  for (std::uint32_t k = 0; k < 10; ++k) h.push_sample(k);
  protocol::DeviceInfo wrong = info_for();
  wrong.gyro_full_scale_dps = 250;  // page 1 corrupted, CRC passing
  CanFrame page;
  protocol::classic::encode_info_page(wrong, 1, 3, kBase, 0, page);
  h.push(page);
  for (std::uint32_t k = 10; k < 20; ++k) h.push_sample(k);
  h.push_info(info_for(), 6);  // the next second's INFO is right again
  h.finish();
  EXPECT_EQ(h.guard().info()->gyro_full_scale_dps, 2000);
  EXPECT_EQ(h.frames(FrameVerdict::Implausible), 1U);
  EXPECT_EQ(h.counters().info_changes, 0U);
}

TEST(FdStream, ChangedInfoRepeatedIsAdopted) {
  Harness h(FrameFormat::Fd);
  h.push_info(info_for(1), 0);
  for (std::uint32_t k = 0; k < 10; ++k) h.push_sample(k);
  protocol::DeviceInfo changed = info_for(1);
  changed.accel_full_scale_g = 16;
  h.push_info(changed, 1);
  EXPECT_EQ(h.guard().info()->accel_full_scale_g, 8);  // once is not enough
  h.push_info(changed, 2);
  EXPECT_EQ(h.guard().info()->accel_full_scale_g, 16);
  EXPECT_EQ(h.counters().info_changes, 1U);
}

}  // namespace
}  // namespace vimu

namespace vimu {
namespace {

// A frozen counter gives two samples one counter; with frames of both lost or corrupted at
// random, every delivered sample is still one that was sent, never RATE of one sample with
// ACCEL and TIME of the other (the sample check binds them).
TEST(ClassicStream, FramesOfTwoSamplesUnderOneCounterNeverMix) {
  std::mt19937 random(5);
  for (int run = 0; run < 20; ++run) {
    Harness h(FrameFormat::Classic);
    std::map<std::uint64_t, SampleRecord> sent;  // by sensor time
    std::uint32_t frozen = 0;
    for (std::uint32_t k = 0; k < 2000; ++k) {
      SampleRecord s = sample_number(k);
      if (k % 50 >= 20 && k % 50 < 23)
        s.counter = frozen;  // three samples under one counter
      else
        frozen = k;
      sent[s.sensor_time_ns] = s;
      auto frames = h.frames_of(s);
      for (auto& frame : frames) {
        const auto roll = random() % 100;
        if (roll < 3) continue;                                                                         // lost
        if (roll < 6) frame.data[1 + random() % 7] ^= static_cast<std::uint8_t>(1U << (random() % 8));  // corrupted
        h.push(frame);
      }
    }
    h.finish();
    std::size_t mixed = 0;
    for (const auto& d : h.out) {
      const auto it = sent.find(d.raw.sensor_time_ns);
      if (it == sent.end() || d.raw.gyro_fs_q31 != it->second.gyro_fs_q31 || d.raw.accel_fs_q31 != it->second.accel_fs_q31) ++mixed;
    }
    EXPECT_EQ(mixed, 0U) << "run " << run << ": " << h.out.size() << " delivered";
    EXPECT_GT(h.out.size(), 1500U) << run;
  }
}

}  // namespace
}  // namespace vimu
