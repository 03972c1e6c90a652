// Sync signals through fake GPIO lines (the kernels here have no GPIO simulator): data-ready
// and camera-trigger pulses, sync-in edges flagged in the nearest sample (or the next when
// the nearest has gone out), the pending-edge bound without loss; and libgpiod's error path for real.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "vimu/drivers/gpio/gpiod_lines.hpp"
#include "vimu/drivers/gpio/sync_signals.hpp"

namespace vimu::drivers::gpio {
namespace {

std::int64_t fake_now_ns = 0;
std::int64_t fake_now() { return fake_now_ns += 1000; }  // every reading advances 1 us

struct FakeOutput final : OutputLine {
  std::vector<std::pair<std::int64_t, bool>> changes;
  void set(bool active) override { changes.emplace_back(fake_now_ns, active); }
};

struct FakeInput final : InputLine {
  std::vector<EdgeEvent> script;  // all edges, in time order
  std::size_t next = 0;
  std::int64_t now = 0;  // edges up to this time are readable
  std::size_t read_pending(EdgeEvent* out, std::size_t capacity) override {
    std::size_t count = 0;
    while (next < script.size() && script[next].timestamp_ns <= now && count < capacity) out[count++] = script[next++];
    return count;
  }
};

TEST(SyncSignals, DataReadyPulsesEverySampleWithAtLeastItsWidth) {
  FakeOutput data_ready, camera;
  SyncSignals signals(&data_ready, {8000, 1}, &camera, {100000, 4}, nullptr, 200, 0, fake_now);
  for (std::uint64_t k = 0; k < 12; ++k) signals.pulse(k);
  // The initial low, then (high, low) per pulse.
  ASSERT_EQ(data_ready.changes.size(), 1 + 2 * 12U);
  for (std::size_t i = 1; i < data_ready.changes.size(); i += 2) {
    EXPECT_TRUE(data_ready.changes[i].second);
    EXPECT_FALSE(data_ready.changes[i + 1].second);
    EXPECT_GE(data_ready.changes[i + 1].first - data_ready.changes[i].first, 8000);
  }
  ASSERT_EQ(camera.changes.size(), 1 + 2 * 3U);  // samples 0, 4, 8
  for (std::size_t i = 1; i < camera.changes.size(); i += 2) {
    EXPECT_GE(camera.changes[i + 1].first - camera.changes[i].first, 100000);
  }
  EXPECT_EQ(signals.counters().data_ready_pulses, 12U);
  EXPECT_EQ(signals.counters().camera_triggers, 3U);
}

TEST(SyncSignals, EachEdgeFlagsItsNearestSampleOrTheNextWhenTheNearestHasGone) {
  const std::uint32_t rate = 200;
  const std::int64_t period = 5'000'000, start = 1'000'000'000;
  std::mt19937_64 random(9);
  FakeInput sync_in;
  std::int64_t t = start + 3 * period;
  for (int i = 0; i < 300; ++i) {
    t += 2 * period + static_cast<std::int64_t>(std::uniform_real_distribution<double>(0, 3.0 * period)(random));
    sync_in.script.push_back({t, true});
    sync_in.script.push_back({t + 1000, false});  // falling edges are ignored
  }
  SyncSignals signals(nullptr, {}, nullptr, {}, &sync_in, rate, start, fake_now);
  std::vector<std::uint64_t> flagged_for_edge;
  const std::uint64_t samples = static_cast<std::uint64_t>((t - start) / period) + 10;
  for (std::uint64_t k = 0; k < samples; ++k) {
    sync_in.now = start + static_cast<std::int64_t>(k) * period;  // the tick runs at the due time
    SyncMark mark;
    if (signals.take_sync_flag(k, mark)) {
      EXPECT_EQ(mark.sample, k);
      flagged_for_edge.push_back(k);
      // Brute force: nearest sample in double precision; available when that sample is made?
      const double nearest = std::round(static_cast<double>(mark.edge_ns - start) / static_cast<double>(period));
      const bool available = mark.edge_ns <= start + static_cast<std::int64_t>(nearest) * period;
      EXPECT_EQ(static_cast<double>(k), available ? nearest : nearest + 1) << mark.edge_ns;
      EXPECT_EQ(mark.late, !available);
    }
  }
  EXPECT_EQ(flagged_for_edge.size(), 300U);  // every rising edge exactly once
  EXPECT_EQ(signals.counters().sync_edges, 300U);
  EXPECT_EQ(signals.counters().sync_flagged_nearest + signals.counters().sync_flagged_late, 300U);
  EXPECT_GT(signals.counters().sync_flagged_nearest, 0U);
  EXPECT_GT(signals.counters().sync_flagged_late, 0U);
}

TEST(SyncSignals, PendingEdgesAreBoundedAndNoneIsLost) {
  FakeInput sync_in;
  for (int i = 0; i < 20; ++i) sync_in.script.push_back({1'000'000'000 + i, true});  // all nearest to sample 200
  sync_in.now = 1'000'000'000 + 100;
  SyncSignals signals(nullptr, {}, nullptr, {}, &sync_in, 200, 0, fake_now);
  SyncMark mark;
  EXPECT_FALSE(signals.take_sync_flag(0, mark));        // all belong to a later sample
  EXPECT_EQ(sync_in.next, SyncSignals::kPendingEdges);  // only what fits was read
  int flags = 0;
  std::uint64_t first = 0;
  for (std::uint64_t k = 1; k < 300; ++k) {
    if (signals.take_sync_flag(k, mark)) {
      if (flags++ == 0) first = k;
    }
  }
  EXPECT_EQ(flags, 20);  // one per sample from 200 on, the last 4 from the line's queue
  EXPECT_EQ(first, 200U);
}

TEST(Gpiod, AMissingChipIsAClearError) {
  try {
    GpiodChip chip("gpiochip_vimu_test_missing");
    FAIL() << "opened a missing chip";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("gpiochip_vimu_test_missing"), std::string::npos) << error.what();
  }
  EXPECT_STREQ(libgpiod_api(), VIMU_EXPECTED_GPIOD_API);
}

}  // namespace
}  // namespace vimu::drivers::gpio
