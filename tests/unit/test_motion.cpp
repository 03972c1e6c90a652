// The noise of a moving IMU (host/motion): the white noise from differences against brute
// force and closed forms, the still detector on records with known still intervals, and the
// segmented Allan estimator against separate estimators merged by hand.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "vimu/host/allan/segmented_allan.hpp"
#include "vimu/host/motion/difference_noise.hpp"
#include "vimu/host/motion/still_detector.hpp"

namespace vimu::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<std::int64_t> white_integers(std::size_t n, double sigma, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, sigma);
  std::vector<std::int64_t> out(n);
  for (auto& v : out) v = std::llround(normal(rng));
  return out;
}

TEST(DifferenceNoise, WhiteVarianceIsTheMeanSquareOfThirdDifferencesOverTwenty) {
  const auto y = white_integers(5000, 300, 1);
  motion::DifferenceNoise noise(2.5);
  for (auto v : y) noise.push(v);
  double sum = 0;  // brute force
  for (std::size_t k = 3; k < y.size(); ++k) {
    const double d = static_cast<double>(y[k] - 3 * y[k - 1] + 3 * y[k - 2] - y[k - 3]);
    sum += d * d;
  }
  const double a = sum / static_cast<double>(y.size() - 3) / 20;
  EXPECT_EQ(noise.terms(), y.size() - 3);
  EXPECT_NEAR(noise.raw_white_variance(), a, 1e-9 * a);
  const auto e = noise.estimate(0.005, 1e-3);
  ASSERT_TRUE(e.white.identified);
  EXPECT_NEAR(e.white.estimate, std::sqrt((a - 2.5) * 0.005) * 1e-3, 1e-9);
}

TEST(DifferenceNoise, WhiteNoiseIsRecoveredInsideItsInterval) {
  // N = sigma sqrt(tau0): sigma 300 LSB, LSB 1e-4 rad/s, 200 Hz.
  const double sigma = 300, scale = 1e-4, tau0 = 0.005;
  const auto y = white_integers(400000, sigma, 2);
  motion::DifferenceNoise noise;
  for (auto v : y) noise.push(v);
  const auto e = noise.estimate(tau0, scale);
  const double truth = sigma * std::sqrt(tau0) * scale;
  ASSERT_TRUE(e.white.identified);
  EXPECT_LT(e.white.low, truth);
  EXPECT_GT(e.white.high, truth);
  // The closed form: Var(a) = 2 x 2.31 a^2 / n (the 3rd differences' correlation), so N's 95 %
  // interval is +- 1.96 sqrt(4.62 / n) / 2: 0.33 %.
  EXPECT_NEAR(e.white.high / e.white.low, 1 + 2 * 1.96 * std::sqrt(4.62 / 400000.0) / 2, 0.0005);
  EXPECT_FALSE(e.quantization.identified);
  EXPECT_GT(e.quantization.high, 0);
}

TEST(DifferenceNoise, QuantizationNoiseIsSeparatedFromWhiteNoise) {
  // y = w + (e_k - e_(k-1)): white of variance a, angle-domain white of variance b.
  const double a = 300 * 300, b = 200 * 200, tau0 = 0.01;
  const auto w = white_integers(600000, std::sqrt(a), 3);
  const auto e = white_integers(600001, std::sqrt(b), 4);
  motion::DifferenceNoise noise;
  for (std::size_t k = 0; k < w.size(); ++k) noise.push(w[k] + e[k + 1] - e[k]);
  const auto est = noise.estimate(tau0, 1.0);
  ASSERT_TRUE(est.quantization.identified);
  const double q = std::sqrt(b) * tau0, n = std::sqrt(a * tau0);
  EXPECT_LT(est.quantization.low, q);
  EXPECT_GT(est.quantization.high, q);
  EXPECT_LT(est.white.low, n);
  EXPECT_GT(est.white.high, n);
}

TEST(DifferenceNoise, AnOutputFilterLeavesNUnidentifiedNotLow) {
  // The mean of two samples: white at low frequencies, quieter near Nyquist. The differences
  // would give N x 0.35; they say they cannot tell.
  const auto w = white_integers(200001, 1000, 6);
  motion::DifferenceNoise filtered, white;
  for (std::size_t k = 1; k < w.size(); ++k) {
    filtered.push((w[k] + w[k - 1]) / 2);
    white.push(w[k]);
  }
  const auto f = filtered.estimate(0.005, 1.0);
  EXPECT_FALSE(f.white_near_nyquist);
  EXPECT_FALSE(f.white.identified);
  EXPECT_TRUE(std::isinf(f.white.high));
  const auto e = white.estimate(0.005, 1.0);
  EXPECT_TRUE(e.white_near_nyquist);
  EXPECT_TRUE(e.white.identified);
}

TEST(DifferenceNoise, AQuadraticMotionLeavesTheWhiteEstimateExactlyUnchanged) {
  const auto y = white_integers(20000, 50, 5);
  motion::DifferenceNoise still, moving;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const auto t = static_cast<std::int64_t>(k);
    still.push(y[k]);
    moving.push(y[k] + 7 * t * t - 123456 * t + 99);  // the 3rd difference of a quadratic is 0
  }
  EXPECT_EQ(still.raw_white_variance(), moving.raw_white_variance());
}

TEST(DifferenceNoise, NothingIsDifferencedAcrossARestart) {
  motion::DifferenceNoise noise;
  for (int k = 0; k < 10; ++k) noise.push(0);
  noise.restart();
  for (int k = 0; k < 10; ++k) noise.push(1000000);  // a step across the restart
  EXPECT_EQ(noise.terms(), 14u);
  EXPECT_EQ(noise.raw_white_variance(), 0.0);
}

// A six-channel record at 200 Hz: white noise, plus motion in known intervals.
struct Record {
  std::vector<std::array<std::int64_t, 6>> samples;
  std::vector<bool> moving;  // truth per sample
};

Record make_record(const std::vector<std::pair<double, double>>& motions_s, double length_s, std::uint32_t seed, double amplitude_lsb) {
  const double rate = 200;
  const auto n = static_cast<std::size_t>(length_s * rate);
  Record r;
  r.samples.resize(n);
  r.moving.assign(n, false);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1000);  // 1000 LSB per sample
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate;
    double motion = 0;
    for (const auto& [start, end] : motions_s) {
      if (t < start || t >= end) continue;
      r.moving[k] = true;
      // A manoeuvre: a swing of 0.4 Hz about an offset (a tilt), its envelope rising and
      // falling over 0.2 s (a sensor picked up and put down).
      const double edge = std::min({1.0, (t - start) / 0.2, (end - t) / 0.2});
      const double envelope = 0.5 * (1 - std::cos(kPi * edge));
      motion = amplitude_lsb * envelope * (0.5 + std::sin(2 * kPi * 0.4 * (t - start)));
    }
    for (std::size_t c = 0; c < 6; ++c) r.samples[k][c] = std::llround(normal(rng) + motion * (c % 2 == 0 ? 1.0 : -0.5));
  }
  return r;
}

struct Verdict {
  std::uint64_t still = 0, moving_called_still = 0, still_truth = 0, runs = 0;
};

Verdict run_detector(const Record& r, motion::StillOptions options = {}) {
  Verdict v;
  std::size_t cursor = 0;
  motion::StillDetector detector(
      6, 200, {}, options,
      [&](const std::int64_t* values, std::uint64_t index) {
        // Emitted samples are an ordered subsequence of the input: find this one.
        while (cursor < r.samples.size() && !std::equal(values, values + 6, r.samples[cursor].begin())) ++cursor;
        ASSERT_LT(cursor, r.samples.size());
        EXPECT_EQ(index, cursor);
        ++v.still;
        if (r.moving[cursor]) ++v.moving_called_still;
        ++cursor;
      },
      [&] { ++v.runs; });
  for (const auto& s : r.samples) detector.push(s.data());
  detector.finish();
  for (bool m : r.moving) v.still_truth += m ? 0 : 1;
  EXPECT_EQ(detector.still_samples() + detector.moving_samples(), r.samples.size());
  return v;
}

TEST(StillDetector, FindsTheStillIntervalsOfARecordWithManoeuvres) {
  // 600 s: still, 30 s manoeuvres at 100, 250, 400 s, then still again; the manoeuvre
  // reaches 20 x the noise of a 0.1 s block mean.
  const Record r = make_record({{100, 130}, {250, 280}, {400, 430}}, 600, 7, 20 * 1000 / std::sqrt(20.0));
  const Verdict v = run_detector(r);
  const double moving_total = static_cast<double>(r.samples.size() - v.still_truth);
  EXPECT_NEAR(static_cast<double>(v.still) / static_cast<double>(v.still_truth), 1.0, 0.05);
  EXPECT_LT(static_cast<double>(v.moving_called_still), 0.01 * moving_total);
  EXPECT_EQ(v.runs, 4u);
}

TEST(StillDetector, AStaticRecordIsOneStillRunWithNoFalseAlarm) {
  const Record r = make_record({}, 1800, 8, 0);
  const Verdict v = run_detector(r);
  EXPECT_EQ(v.still, r.samples.size());
  EXPECT_EQ(v.runs, 1u);
}

TEST(StillDetector, ASlowTurnIsSeenByTheLongerBlocks) {
  // A ramp of 0.5 block-mean sigmas per 0.1 s block: invisible to 0.1 s blocks, plain over 1 s.
  const double rate = 200, sigma = 1000, block_sigma = sigma / std::sqrt(20.0);
  Record r = make_record({}, 120, 9, 0);
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const double t = static_cast<double>(k) / rate;
    if (t < 40 || t >= 80) continue;
    r.moving[k] = true;
    r.samples[k][3] += std::llround(0.5 * block_sigma * 10 * (t - 40));
  }
  const Verdict v = run_detector(r);
  EXPECT_LT(v.moving_called_still, static_cast<std::uint64_t>(0.01 * 40 * rate));
  motion::StillOptions one_scale;
  one_scale.scales = 1;
  EXPECT_GT(run_detector(r, one_scale).moving_called_still, static_cast<std::uint64_t>(0.5 * 40 * rate));
}

TEST(StillDetector, ShortStillRunsBetweenMotionAreDroppedAndAStillPieceIsKeptWhole) {
  // 1 s still between two manoeuvres (min_still_s is 2 s): dropped.
  const Record r = make_record({{0, 10}, {11, 20}}, 20, 10, 20 * 1000 / std::sqrt(20.0));
  EXPECT_EQ(run_detector(r).still, 0u);
  // A 0.5 s record that never moves: kept whole.
  const Record short_still = make_record({}, 0.5, 11, 0);
  EXPECT_EQ(run_detector(short_still).still, short_still.samples.size());
}

TEST(StillDetector, StateIsBoundedWhateverTheLength) {
  motion::StillDetector detector(
      6, 200, {}, {}, [](const std::int64_t*, std::uint64_t) {}, [] {});
  const auto y = white_integers(600000, 1000, 12);
  std::array<std::int64_t, 6> s{};
  std::size_t after_short = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    s.fill(y[k]);
    detector.push(s.data());
    if (k == 20000) after_short = detector.state_bytes();
  }
  EXPECT_EQ(detector.state_bytes(), after_short);
  EXPECT_LT(after_short, 64u * 1024);
}

TEST(SegmentedAllan, OnePieceEqualsOneEstimatorAndTwoPiecesEqualTheirMerge) {
  const auto a = white_integers(30000, 100, 13), b = white_integers(20000, 100, 14);
  allan::SegmentedAllan segmented(1);
  allan::StreamingAllan first, second;
  for (auto v : a) {
    segmented.push(&v);
    first.push(v);
  }
  const auto one = segmented.levels(0);
  const auto direct = first.estimates();
  ASSERT_EQ(one.size(), direct.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i].avar_overlapping, direct[i].avar_overlapping);
  segmented.end_segment();
  for (auto v : b) {
    segmented.push(&v);
    second.push(v);
  }
  const auto merged = segmented.levels(0);
  const auto fa = first.estimates(), fb = second.estimates();
  for (const auto& level : merged) {
    double sum = 0;
    std::uint64_t terms = 0;
    for (const auto* list : {&fa, &fb}) {
      for (const auto& l : *list) {
        if (l.cluster_size != level.cluster_size) continue;
        sum += l.avar_overlapping * static_cast<double>(l.terms_overlapping);
        terms += l.terms_overlapping;
      }
    }
    EXPECT_EQ(level.terms_overlapping, terms);
    EXPECT_NEAR(level.avar_overlapping, sum / static_cast<double>(terms), 1e-12 * level.avar_overlapping);
  }
  EXPECT_EQ(segmented.blocks(0, 1.0).size(), 2u);
}

}  // namespace
}  // namespace vimu::host

#include "vimu/host/daemon/noise_monitor.hpp"

namespace vimu::host::daemon {
namespace {

constexpr NoiseMonitor::Quanta kLsb = {1e-6, 1e-6, 1e-6, 1e-5, 1e-5, 1e-5};

TEST(NoiseMonitor, LostSamplesSplitTheSeriesLikeVimuAllanGapsSplit) {
  NoiseMonitor monitor(kLsb, 200, nullptr, false);
  allan::StreamingAllan before, after;
  const auto y = white_integers(40000, 200, 21);
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (k >= 20000 && k < 20100) continue;  // 100 samples lost
    const double v = static_cast<double>(y[k]) * kLsb[0];
    monitor.add({v, v, v, v * 10, v * 10, v * 10}, static_cast<std::int64_t>(k) * 5'000'000, 0);
    (k < 20000 ? before : after).push(y[k] - y[0]);
  }
  EXPECT_EQ(monitor.motion().gaps, 1u);
  std::vector<allan::LevelEstimate> expected;
  allan::merge_levels(expected, before.estimates());
  allan::merge_levels(expected, after.estimates());
  const NoiseSnapshot s = monitor.snapshot(0, 0.005);
  ASSERT_EQ(s.levels[0].size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(s.levels[0][i].terms_overlapping, expected[i].terms_overlapping);
    EXPECT_NEAR(s.levels[0][i].avar_overlapping, expected[i].avar_overlapping, 1e-9 * expected[i].avar_overlapping);
  }
}

TEST(NoiseMonitor, AMovingSensorGetsItsWhiteNoiseFromTheDifferencesAndNoRandomWalk) {
  NoiseMonitor monitor(kLsb, 200);
  std::mt19937_64 rng(22);
  std::normal_distribution<double> normal(0, 1);
  const double sigma_gyro = 0.01, sigma_accel = 0.02;  // per sample: N = sigma / sqrt(200)
  for (int k = 0; k < 200 * 300; ++k) {
    const double t = k / 200.0;
    const double turn = 0.8 * std::sin(2 * kPi * 0.3 * t), sway = 3 * std::sin(2 * kPi * 0.2 * t + 1);
    monitor.add({turn + sigma_gyro * normal(rng), 0.5 * turn + sigma_gyro * normal(rng), sigma_gyro * normal(rng),
                 sway + sigma_accel * normal(rng), sigma_accel * normal(rng), 9.81 + 0.3 * turn + sigma_accel * normal(rng)},
                static_cast<std::int64_t>(k) * 5'000'000, 0);
  }
  monitor.set_fits(NoiseMonitor::fit(monitor.snapshot(0, 0.005)));
  const MotionCounts m = monitor.motion();
  EXPECT_LT(m.still_s, 3.0);
  EXPECT_TRUE(m.moving_now);
  for (std::size_t c = 0; c < kChannels; ++c) {
    const ChannelNoise n = monitor.channel_noise(c);
    const double truth = (c < 3 ? sigma_gyro : sigma_accel) / std::sqrt(200.0);
    ASSERT_TRUE(n.white.identified) << c;
    EXPECT_STREQ(n.white.source, "moving");
    // sd of N is 0.44 % here (interval coverage is checked over many seeds in the statistics tests).
    EXPECT_NEAR(n.white.estimate / truth, 1.0, 0.03) << c;
    EXPECT_FALSE(n.random_walk.identified) << c;
  }
}

}  // namespace
}  // namespace vimu::host::daemon

#include <filesystem>
#include <fstream>

#include "vimu/host/motion/reference_imu.hpp"

namespace vimu::host::motion {
namespace {

// A TUM line of a body on a circle of radius 2 m at 0.5 rad/s, yawing with it.
std::string circle_line(double t) {
  const double a = 0.5 * t;
  char line[200];
  std::snprintf(line, sizeof line, "%.6f %.9f %.9f 1 0 0 %.12f %.12f\n", t, 2 * std::cos(a), 2 * std::sin(a), std::sin((a + kPi / 2) / 2),
                std::cos((a + kPi / 2) / 2));
  return line;
}

TEST(GrowingReference, CoversWhatTheFileHasAndFollowsItAsItGrows) {
  const std::string path = (std::filesystem::temp_directory_path() / "vimu_growing_reference.tum").string();
  {
    std::ofstream out(path);
    out << "# timestamp tx ty tz qx qy qz qw\n";
    for (int k = 0; k <= 500; ++k) out << circle_line(k * 0.01);  // 5 s
  }
  GrowingReference reference(path, {});
  EXPECT_TRUE(reference.covers(2'000'000'000));
  EXPECT_FALSE(reference.covers(4'900'000'000));  // within the last 0.25 s: the spline's free end
  double imu[6];
  reference.at(2'000'000'000, imu);
  // Body rate 0.5 rad/s about z; specific force: centripetal 0.5 m/s^2 towards the centre (body -y
  // after the yaw) plus 9.81 up.
  EXPECT_NEAR(imu[2], 0.5, 1e-4);
  EXPECT_NEAR(imu[0], 0.0, 1e-4);
  EXPECT_NEAR(std::hypot(imu[3], imu[4]), 0.5, 1e-3);
  EXPECT_NEAR(imu[5], 9.81, 1e-3);
  {
    std::ofstream out(path, std::ios::app);
    for (int k = 501; k <= 1000; ++k) out << circle_line(k * 0.01);  // 5 s more
  }
  EXPECT_FALSE(reference.covers(4'950'000'000));  // polled less than 0.1 s of sample time ago
  EXPECT_TRUE(reference.covers(5'100'000'000));
  EXPECT_TRUE(reference.covers(4'950'000'000));
  reference.at(7'000'000'000, imu);
  EXPECT_NEAR(imu[2], 0.5, 1e-4);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vimu::host::motion
