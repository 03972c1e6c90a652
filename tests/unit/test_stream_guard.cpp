// Assembly and the stream guard (protocol/*_assembler, host/stream/stream_guard) through
// host::BusDecoder: the classification of every kind of frame fault, restarts, resyncs, and
// the accounting rule that every frame gets exactly one verdict (checked after every test).
// Frames whose CRC passes by chance: test_stream_guard_chance.cpp.
#include "stream_guard_harness.hpp"

namespace vimu::stream_test {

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

}  // namespace vimu::stream_test
