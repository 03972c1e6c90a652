// The clock aligner against a known offset and drift with one-sided jitter, and in the
// field conditions: a host that joins a running stream (a backlog burst), a
// receive clock that steps forward or back, a sensor restart, delay spikes, heavy jitter.
// Honesty: whenever the estimate says valid, it is within 50 ppm of the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vimu/host/clock/clock_aligner.hpp"

namespace vimu::host {
namespace {

constexpr std::int64_t kPeriodNs = 5'000'000;  // 200 Hz
constexpr std::int64_t kOffsetNs = 1'700'000'000'000'000'000LL;

// A sensor whose clock runs `drift_ppm` fast; sample k is taken at host time k * period.
struct Sensor {
  double drift_ppm = 100;
  std::int64_t sensor_start_ns = 0;
  std::int64_t sensor_ns(std::int64_t k) const {
    return sensor_start_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(k * kPeriodNs) * (1 + drift_ppm * 1e-6)));
  }
};

// Feeds the aligner and checks the honesty rule at every sample.
struct HonestRun {
  clock::ClockAligner aligner;
  double truth_ppm;
  std::uint64_t dishonest = 0;
  std::uint64_t valid_samples = 0;
  explicit HonestRun(double truth) : truth_ppm(truth) {}
  void add(std::int64_t sensor, std::int64_t receive) {
    aligner.add(sensor, receive);
    const clock::ClockEstimate e = aligner.estimate();
    if (e.valid) {
      ++valid_samples;
      if (std::fabs(e.drift_ppm - truth_ppm) > 50) ++dishonest;
    }
  }
};

TEST(ClockAligner, FindsDriftAndOffsetUnderOneSidedJitter) {
  for (double drift_ppm : {100.0, -35.0, 0.0}) {
    HonestRun run(drift_ppm);
    std::mt19937_64 random(4);
    std::exponential_distribution<double> jitter(1.0 / 300000);  // mean 300 us, never negative
    const Sensor sensor{drift_ppm, 0};
    for (std::int64_t k = 0; k < 200 * 60; ++k) {  // 60 s at 200 Hz
      run.add(sensor.sensor_ns(k), kOffsetNs + k * kPeriodNs + 50'000 + static_cast<std::int64_t>(jitter(random)));
    }
    const clock::ClockEstimate e = run.aligner.estimate();
    ASSERT_TRUE(e.valid);
    EXPECT_NEAR(e.drift_ppm, drift_ppm, 2.0);  // within 2 ppm after 60 s
    EXPECT_NEAR(e.drift_ppm, drift_ppm, 0.1);  // what the minimum filter actually gives
    EXPECT_LT(e.drift_half_width_ppm, 1.0);
    EXPECT_EQ(run.dishonest, 0U);
    // The host time of a sample: the true send time plus the minimum delay, within 20 us.
    const std::int64_t k = 59 * 200;
    EXPECT_NEAR(static_cast<double>(run.aligner.host_time_ns(sensor.sensor_ns(k)) - (kOffsetNs + k * kPeriodNs + 50'000)), 0, 20'000)
        << drift_ppm;
  }
}

// A host that joins 5 s late (or restarts mid-stream) first reads seconds of queued samples
// within milliseconds: the issue measured +133,708 ppm after 20 s, valid.
TEST(ClockAligner, BacklogBurstOfAHostThatJoinsLate) {
  for (std::int64_t sensor_start : {std::int64_t{0}, std::int64_t{3'600'000'000'000}}) {  // a fresh sensor, and one running for an hour
    HonestRun run(100);
    std::mt19937_64 random(7);
    std::exponential_distribution<double> jitter(1.0 / 200000);
    const Sensor sensor{100, sensor_start};
    const std::int64_t join_k = 1000;  // 5 s of backlog
    for (std::int64_t k = 0; k < 200 * 65; ++k) {
      const std::int64_t sent = kOffsetNs + k * kPeriodNs;
      // Queued samples leave the kernel buffer in 4 KiB reads, 78 at a time, 100 us apart.
      const std::int64_t arrival = k < join_k ? kOffsetNs + join_k * kPeriodNs + (k / 78) * 100'000 : sent + 80'000;
      run.add(sensor.sensor_ns(k), arrival + static_cast<std::int64_t>(jitter(random)));
      if (k == join_k + 20 * 200) {
        EXPECT_EQ(run.dishonest, 0U);
      }
    }
    const clock::ClockEstimate e = run.aligner.estimate();
    ASSERT_TRUE(e.valid);
    EXPECT_NEAR(e.drift_ppm, 100, 2.0);  // within 60 s of joining
    EXPECT_EQ(run.dishonest, 0U);
    EXPECT_GT(e.burst_samples, 900U);
    EXPECT_EQ(e.receive_steps, 0U);
  }
}

TEST(ClockAligner, HostTimesOfABacklogComeFromItsNewestSample) {
  clock::ClockAligner aligner;
  const Sensor sensor{0, 0};
  for (std::int64_t k = 0; k < 1000; ++k) aligner.add(sensor.sensor_ns(k), kOffsetNs + 1000 * kPeriodNs);  // all at once
  EXPECT_FALSE(aligner.settled());
  aligner.add(sensor.sensor_ns(1000), kOffsetNs + 1000 * kPeriodNs + 10'000);  // still in the last read
  aligner.add(sensor.sensor_ns(1001), kOffsetNs + 1001 * kPeriodNs + 10'000);  // the first in real time
  EXPECT_TRUE(aligner.settled());
  // Sample 0 was taken 5 s before the burst arrived, and its host time says so: its send
  // time plus the minimum delay (10 us), not its arrival.
  EXPECT_NEAR(static_cast<double>(aligner.host_time_ns(sensor.sensor_ns(0)) - kOffsetNs), 10'000, 1'000);
}

TEST(ClockAligner, ReceiveClockStepsAreTakenOutAndHostTimesStayContinuous) {
  for (std::int64_t step : {std::int64_t{100'000'000'000}, std::int64_t{-100'000'000'000}, std::int64_t{2'000'000'000}}) {
    HonestRun run(-20);
    std::mt19937_64 random(3);
    std::exponential_distribution<double> jitter(1.0 / 100000);
    const Sensor sensor{-20, 0};
    std::int64_t last_host = 0;
    std::int64_t largest_host_step = 0;
    for (std::int64_t k = 0; k < 200 * 80; ++k) {
      const std::int64_t receive =
          kOffsetNs + k * kPeriodNs + 30'000 + static_cast<std::int64_t>(jitter(random)) + (k >= 200 * 30 ? step : 0);
      run.add(sensor.sensor_ns(k), receive);
      const std::int64_t host = run.aligner.host_time_ns(sensor.sensor_ns(k));
      if (k > 0) largest_host_step = std::max<std::int64_t>(largest_host_step, std::llabs(host - last_host));
      last_host = host;
    }
    const clock::ClockEstimate e = run.aligner.estimate();
    EXPECT_EQ(e.receive_steps, 1U) << step;
    EXPECT_NEAR(static_cast<double>(e.last_step_ns), static_cast<double>(step), 1e6) << step;
    EXPECT_LT(largest_host_step, kPeriodNs + 1'000'000) << step;  // no jump in host times
    ASSERT_TRUE(e.valid);
    EXPECT_NEAR(e.drift_ppm, -20, 2.0);
    EXPECT_EQ(run.dishonest, 0U);
  }
}

TEST(ClockAligner, DelaySpikeIsNotAStep) {
  clock::ClockAligner aligner;
  const Sensor sensor{0, 0};
  for (std::int64_t k = 0; k < 200 * 30; ++k) {
    std::int64_t receive = kOffsetNs + k * kPeriodNs + 20'000;
    if (k >= 2000 && k < 2040) receive = kOffsetNs + 2040 * kPeriodNs + 200'000'000 - (2040 - k) * 1000;  // 200 ms stall, then a burst
    aligner.add(sensor.sensor_ns(k), receive);
  }
  EXPECT_EQ(aligner.estimate().receive_steps, 0U);
}

TEST(ClockAligner, NewEpochRelearnsTheOffsetAndIsNotValidAtOnce) {
  clock::ClockAligner aligner;
  const Sensor sensor{50, 0};
  std::int64_t k = 0;
  for (; k < 200 * 20; ++k) aligner.add(sensor.sensor_ns(k), kOffsetNs + k * kPeriodNs + 10'000);
  ASSERT_TRUE(aligner.estimate().valid);
  aligner.new_epoch();  // the sensor rebooted: its clock starts again from zero
  const Sensor rebooted{50, -sensor.sensor_ns(k + 100)};
  EXPECT_FALSE(aligner.estimate().valid);
  for (std::int64_t j = k + 100; j < k + 100 + 200 * 20; ++j) {
    aligner.add(rebooted.sensor_ns(j), kOffsetNs + j * kPeriodNs + 10'000);
  }
  const clock::ClockEstimate e = aligner.estimate();
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.drift_ppm, 50, 2.0);
  EXPECT_EQ(e.epochs, 2U);
  const std::int64_t j = k + 100 + 200 * 10;
  EXPECT_NEAR(static_cast<double>(aligner.host_time_ns(rebooted.sensor_ns(j)) - (kOffsetNs + j * kPeriodNs + 10'000)), 0, 20'000);
}

TEST(ClockAligner, HeavyJitterIsNotCalledValidEarly) {
  HonestRun run(300);
  std::mt19937_64 random(9);
  std::exponential_distribution<double> jitter(1.0 / 20'000'000);  // mean 20 ms
  const Sensor sensor{300, 0};
  for (std::int64_t k = 0; k < 200 * 120; ++k) {
    run.add(sensor.sensor_ns(k), kOffsetNs + k * kPeriodNs + static_cast<std::int64_t>(jitter(random)));
  }
  EXPECT_EQ(run.dishonest, 0U);
  EXPECT_NEAR(run.aligner.estimate().drift_ppm, 300, 5);
}

}  // namespace
}  // namespace vimu::host
