// Classic reassembly and the classification of every kind of frame fault.
#include <gtest/gtest.h>

#include <vector>

#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/classic_reassembler.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu {
namespace {

using protocol::CanFrame;
using protocol::FrameVerdict;
using protocol::SampleRecord;
using protocol::classic::Reassembler;

constexpr std::uint16_t kBase = protocol::kDefaultBusBaseId;
constexpr std::uint32_t kRateHz = 200;

SampleRecord sample_number(std::uint32_t k) {
  SampleRecord s;
  s.counter = k;
  s.sensor_time_ns = static_cast<std::uint64_t>(k) * 1000000000ULL / kRateHz;
  for (std::size_t i = 0; i < 3; ++i) {
    s.gyro_fs_q31[i] = static_cast<std::int32_t>((k * 7919U + i * 104729U) % 65521U) << 12;
    s.accel_fs_q31[i] = -(static_cast<std::int32_t>((k * 6151U + i * 7877U) % 32749U) << 13);
  }
  s.temperature_degc_q8 = static_cast<std::int16_t>(25 * 256 + static_cast<int>(k % 64) * 16);
  s.status = static_cast<std::uint8_t>(k % 16);
  return s;
}

protocol::classic::SampleFrames frames_of(std::uint32_t k, std::uint8_t node = 0) {
  protocol::classic::SampleFrames frames;
  protocol::classic::encode_sample(sample_number(k), kBase, node, frames);
  return frames;
}

struct Harness {
  Reassembler reassembler{0, kBase};
  std::vector<SampleRecord> out;
  std::vector<FrameVerdict> verdicts;
  void push(const CanFrame& frame) {
    verdicts.push_back(reassembler.push(frame));
    SampleRecord s;
    while (reassembler.pop(s)) out.push_back(s);
  }
  void push_sample(std::uint32_t k) {
    for (const auto& f : frames_of(k)) push(f);
  }
  void push_info(std::uint8_t first_counter = 0) {
    protocol::DeviceInfo info;
    info.output_rate_hz = kRateHz;
    info.gyro_full_scale_dps = 2000;
    info.accel_full_scale_g = 8;
    for (std::uint8_t page = 0; page < 3; ++page) {
      CanFrame frame;
      protocol::classic::encode_info_page(info, page, static_cast<std::uint8_t>(first_counter + page), kBase, 0, frame);
      push(frame);
    }
  }
  const protocol::ReceiverCounters& counters() const { return reassembler.counters(); }
  std::uint64_t frames(FrameVerdict v) const { return counters().frames_with(v); }
};

TEST(Reassembler, InOrderStreamAcrossCounterWraps) {
  Harness h;
  for (std::uint32_t k = 0; k < 700; ++k) h.push_sample(k);
  ASSERT_EQ(h.out.size(), 700U);
  for (std::uint32_t k = 0; k < 700; ++k) EXPECT_EQ(h.out[k].counter, k % 256);
  EXPECT_EQ(h.frames(FrameVerdict::Accepted), 2100U);
  EXPECT_EQ(h.counters().total_frames(), 2100U);
  EXPECT_EQ(h.counters().samples_lost + h.counters().samples_incomplete + h.counters().startup_partial, 0U);
}

TEST(Reassembler, MissingFrameMakesIncompleteSample) {
  Harness h;
  for (std::uint32_t k = 0; k < 10; ++k) {
    auto f = frames_of(k);
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(k == 5 && i == 0)) h.push(f[i]);
    }
  }
  EXPECT_EQ(h.out.size(), 9U);
  EXPECT_EQ(h.counters().samples_incomplete, 1U);
  EXPECT_EQ(h.counters().samples_lost, 0U);
  for (const auto& s : h.out) EXPECT_NE(s.counter, 5U);
}

TEST(Reassembler, WholeSamplesMissingAreLost) {
  Harness h;
  for (std::uint32_t k = 0; k < 20; ++k) {
    if (k < 5 || k > 7) h.push_sample(k);
  }
  EXPECT_EQ(h.out.size(), 17U);
  EXPECT_EQ(h.counters().samples_lost, 3U);
  EXPECT_EQ(h.counters().samples_incomplete, 0U);
}

TEST(Reassembler, DuplicateFrameIsCountedAndIgnored) {
  Harness h;
  for (std::uint32_t k = 0; k < 10; ++k) {
    auto f = frames_of(k);
    h.push(f[0]);
    h.push(f[1]);
    if (k == 4) h.push(f[1]);
    h.push(f[2]);
    if (k == 6) h.push(f[2]);
  }
  EXPECT_EQ(h.out.size(), 10U);
  EXPECT_EQ(h.frames(FrameVerdict::Duplicate), 2U);
  EXPECT_EQ(h.frames(FrameVerdict::Accepted), 30U);
}

TEST(Reassembler, FrozenCounterIsStale) {
  Harness h;
  for (std::uint32_t k = 0; k < 5; ++k) h.push_sample(k);
  // The sender's counter sticks at 4 while its data moves on for three samples.
  for (std::uint32_t k = 5; k < 8; ++k) {
    SampleRecord s = sample_number(k);
    s.counter = 4;
    protocol::classic::SampleFrames frames;
    protocol::classic::encode_sample(s, kBase, 0, frames);
    for (const auto& f : frames) h.push(f);
  }
  for (std::uint32_t k = 8; k < 12; ++k) h.push_sample(k);
  EXPECT_EQ(h.frames(FrameVerdict::Stale), 9U);
  EXPECT_EQ(h.out.size(), 9U);
  EXPECT_EQ(h.counters().samples_lost, 3U);  // numbers 5, 6, 7 never arrived with their own counter
}

TEST(Reassembler, LateFramesAreReordered) {
  Harness h;
  for (std::uint32_t k = 0; k < 5; ++k) h.push_sample(k);
  h.push_sample(6);
  h.push_sample(5);  // arrives after 6 was complete
  for (std::uint32_t k = 7; k < 10; ++k) h.push_sample(k);
  EXPECT_EQ(h.frames(FrameVerdict::Reordered), 3U);
  EXPECT_EQ(h.counters().samples_lost, 1U);
  EXPECT_EQ(h.out.size(), 9U);
  for (std::size_t i = 1; i < h.out.size(); ++i) {
    EXPECT_EQ(static_cast<std::uint8_t>(h.out[i].counter - h.out[i - 1].counter) < 128, true);
  }
}

TEST(Reassembler, InterleavedGroupsStillComplete) {
  Harness h;
  auto a = frames_of(0);
  auto b = frames_of(1);
  h.push(a[0]);
  h.push(a[1]);
  h.push(b[0]);
  h.push(a[2]);
  h.push(b[1]);
  h.push(b[2]);
  EXPECT_EQ(h.out.size(), 2U);
  EXPECT_EQ(h.frames(FrameVerdict::Accepted), 6U);
}

TEST(Reassembler, OtherNodesFrameOnOurIdIsMisrouted) {
  Harness h;
  h.push_sample(0);
  auto other = frames_of(1, 3);  // node 3's frames
  CanFrame misrouted = other[0];
  misrouted.id = protocol::frame_id(kBase, 0, protocol::FrameKind::Rate);
  h.push(misrouted);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::Misrouted);
  // And node 3's own frames are simply not ours.
  h.push(other[1]);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::Foreign);
}

TEST(Reassembler, LongGapIsMeasuredWithTimeWhenRateKnown) {
  Harness h;
  h.push_info();
  for (std::uint32_t k = 0; k < 10; ++k) h.push_sample(k);
  for (std::uint32_t k = 310; k < 320; ++k) h.push_sample(k);  // 300 lost: counter moved by 300 = 44 mod 256
  EXPECT_EQ(h.counters().samples_lost, 300U);
  EXPECT_EQ(h.out.size(), 20U);
}

TEST(Reassembler, GapBeyondHalfRangeResynchronizes) {
  Harness h;
  h.push_info();
  for (std::uint32_t k = 0; k < 10; ++k) h.push_sample(k);
  for (std::uint32_t k = 210; k < 230; ++k) h.push_sample(k);  // counter moved by 200: looks "backward"
  EXPECT_EQ(h.counters().resyncs, 1U);
  EXPECT_EQ(h.frames(FrameVerdict::Reordered), 5U);  // until kResyncAfterBackwardFrames
  EXPECT_EQ(h.counters().samples_lost, 201U);        // 10..209, plus 210 spent on detection
  EXPECT_EQ(h.counters().samples_incomplete, 1U);    // 211: resync happened at its TIME frame
  EXPECT_EQ(h.out.size(), 10U + 18U);
}

TEST(Reassembler, StartingMidSampleIsNotAnError) {
  Harness h;
  auto first = frames_of(0);
  h.push(first[1]);
  h.push(first[2]);
  for (std::uint32_t k = 1; k < 5; ++k) h.push_sample(k);
  EXPECT_EQ(h.counters().startup_partial, 1U);
  EXPECT_EQ(h.counters().samples_incomplete, 0U);
  EXPECT_EQ(h.out.size(), 4U);
}

TEST(Reassembler, UnpoppedSamplesOverflowCounted) {
  Reassembler r(0, kBase);
  for (std::uint32_t k = 0; k < Reassembler::kOutputQueue + 2; ++k) {
    for (const auto& f : frames_of(k)) r.push(f);
  }
  EXPECT_EQ(r.counters().output_overflow, 2U);
  SampleRecord s;
  ASSERT_TRUE(r.pop(s));
  EXPECT_EQ(s.counter, 2U);  // the oldest two were dropped
}

TEST(Reassembler, FinishClosesOpenGroups) {
  Harness h;
  h.push_sample(0);
  auto f = frames_of(1);
  h.push(f[0]);
  h.reassembler.finish();
  EXPECT_EQ(h.counters().samples_incomplete, 1U);
}

TEST(Reassembler, BadLengthFormatAndForeign) {
  Harness h;
  auto f = frames_of(0);
  CanFrame shortened = f[0];
  shortened.length = 7;
  h.push(shortened);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::BadLength);
  CanFrame as_fd = f[1];
  as_fd.format = protocol::FrameFormat::Fd;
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

TEST(Reassembler, InfoPageOutOfRangeIsBadLayout) {
  Harness h;
  CanFrame frame;
  frame.id = protocol::frame_id(kBase, 0, protocol::FrameKind::Info);
  frame.length = 8;
  frame.data[2] = 3;  // no page 3
  frame.data[0] = protocol::classic::frame_crc(frame.id, frame.data.data());
  h.push(frame);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::BadLayout);
  frame.data[2] = 0;
  frame.data[7] = 1;  // reserved byte of page 0
  frame.data[0] = protocol::classic::frame_crc(frame.id, frame.data.data());
  h.push(frame);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::BadLayout);
  EXPECT_FALSE(h.reassembler.has_info());
}

TEST(Reassembler, InfoPagesAssembleAndRepeatIsDuplicate) {
  Harness h;
  h.push_info(10);
  EXPECT_TRUE(h.reassembler.has_info());
  EXPECT_EQ(h.reassembler.info().output_rate_hz, kRateHz);
  CanFrame frame;
  protocol::DeviceInfo info = h.reassembler.info();
  protocol::classic::encode_info_page(info, 2, 12, kBase, 0, frame);
  h.push(frame);
  EXPECT_EQ(h.verdicts.back(), FrameVerdict::Duplicate);
}

// FD receiver: the same classes with a 32-bit counter.
struct FdHarness {
  protocol::fd::Receiver receiver{0, kBase};
  std::vector<SampleRecord> out;
  FrameVerdict push(const CanFrame& frame) {
    SampleRecord s;
    const FrameVerdict v = receiver.push(frame, s);
    if (v == FrameVerdict::Accepted && frame.id == protocol::frame_id(kBase, 0, protocol::FrameKind::FdSample)) {
      out.push_back(s);
    }
    return v;
  }
  CanFrame frame(std::uint32_t k, std::uint8_t node = 0) {
    CanFrame f;
    protocol::fd::encode_sample(sample_number(k), kBase, node, f);
    return f;
  }
};

TEST(FdReceiver, Classification) {
  FdHarness h;
  EXPECT_EQ(h.push(h.frame(0)), FrameVerdict::Accepted);
  EXPECT_EQ(h.push(h.frame(1)), FrameVerdict::Accepted);
  EXPECT_EQ(h.push(h.frame(1)), FrameVerdict::Duplicate);
  SampleRecord frozen = sample_number(2);
  frozen.counter = 1;
  CanFrame f;
  protocol::fd::encode_sample(frozen, kBase, 0, f);
  EXPECT_EQ(h.push(f), FrameVerdict::Stale);
  EXPECT_EQ(h.push(h.frame(5)), FrameVerdict::Accepted);  // 2, 3, 4 lost
  EXPECT_EQ(h.push(h.frame(4)), FrameVerdict::Reordered);
  CanFrame misrouted = h.frame(6, 9);
  misrouted.id = protocol::frame_id(kBase, 0, protocol::FrameKind::FdSample);
  EXPECT_EQ(h.push(misrouted), FrameVerdict::Misrouted);
  CanFrame reserved = h.frame(7);
  reserved.data[45] = 1;
  const std::uint32_t crc = protocol::fd::frame_crc(reserved.id, reserved.data.data(), reserved.length);
  for (std::size_t i = 0; i < 4; ++i) reserved.data[i] = static_cast<std::uint8_t>(crc >> (8 * i));
  EXPECT_EQ(h.push(reserved), FrameVerdict::BadLayout);
  CanFrame wrong_length = h.frame(8);
  wrong_length.length = 32;
  EXPECT_EQ(h.push(wrong_length), FrameVerdict::BadLength);
  EXPECT_EQ(h.push(h.frame(8, 2)), FrameVerdict::Foreign);
  const auto& c = h.receiver.counters();
  EXPECT_EQ(c.samples_complete, 3U);
  EXPECT_EQ(c.samples_lost, 3U);
  EXPECT_EQ(c.total_frames(), 10U);
  ASSERT_EQ(h.out.size(), 3U);
  EXPECT_EQ(h.out[2], sample_number(5));
}

}  // namespace
}  // namespace vimu
