// Frames whose CRC passes by chance (re-sealed here, as a chance pass looks) through
// host::BusDecoder: nothing they carry moves the stream, and no sample mixes two.
#include "stream_guard_harness.hpp"

namespace vimu::stream_test {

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

}  // namespace vimu::stream_test
