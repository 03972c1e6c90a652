// One statistical test per error term of the extended model (label: statistics), each
// against the term's closed form and each failing when the term is removed or wrong:
// Gauss-Markov stationary sigma and correlation (at the sigma 4.9e-6 and 7e-5 rad/s,
// tau 1000 s, 200 Hz, where a Q32 state had rounded the decay away), the output filter's
// variance and lags, the quantization noise's lags, a sinusoid's amplitude, frequency and
// phase spread, a narrow-band oscillation's autocovariance, rounding to the sensor's LSB, and the stream table (a new term moves no
// other draw; ids 0-35 are the original jumps).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <complex>
#include <vector>

#include "vimu/firmware/errors/error_model.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/firmware/math/exp_log.hpp"
#include "vimu/firmware/math/gaussian.hpp"

namespace vimu::firmware {
namespace {

double si(Q32 value) { return std::ldexp(static_cast<double>(value.raw()), -32); }
Q32 q32(double value) { return Q32::from_raw(std::llround(std::ldexp(value, 32))); }

struct Moments {
  double n = 0, sum = 0, sum2 = 0, cross = 0, start2 = 0;
  void add(double start, double end) {
    n += 1;
    sum += end;
    sum2 += end * end;
    cross += start * end;
    start2 += start * start;
  }
  double variance() const { return sum2 / n - (sum / n) * (sum / n); }
  double correlation() const { return cross / std::sqrt(sum2 * start2); }
};

// Many seeds, each a Gauss-Markov process from its stationary start: the spread after a
// long run is the stationary sigma, and the start-end correlation is phi^steps.
TEST(GaussMarkovTerm, StationarySigmaAndCorrelationAtLongCorrelationTimes) {
  constexpr std::uint32_t kRate = 200;
  constexpr double kTime = 1000;
  constexpr std::uint64_t kSteps = 40000;  // 200 s
  const double sigmas[3] = {4.9e-6, 7e-5, 4.9e-6};
  const double times[3] = {kTime, kTime, 20};  // z: a short one as well
  SensorErrors errors;
  for (std::size_t axis = 0; axis < 3; ++axis) errors.axes[axis].bias_instability[0] = {q32(sigmas[axis]), q32(times[axis])};
  std::array<Moments, 3> moments;
  const std::array<Q32, 3> zero{};
  for (std::uint64_t seed = 1; seed <= 3000; ++seed) {
    SensorErrorModel model;
    model.configure(errors, kBiasInstability, kRate, Xoshiro256(seed), 0);
    std::array<double, 3> start{};
    for (std::size_t axis = 0; axis < 3; ++axis) start[axis] = si(model.bias().instability[axis][0]);
    for (std::uint64_t k = 0; k < kSteps; ++k) model.apply(zero, zero, Q32{});
    for (std::size_t axis = 0; axis < 3; ++axis) moments[axis].add(start[axis], si(model.bias().instability[axis][0]));
  }
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const double sigma = std::sqrt(moments[axis].variance());
    const double expected_correlation = std::exp(-static_cast<double>(kSteps) / kRate / times[axis]);
    std::printf("axis %zu: sigma %.4g (set %.4g, ratio %.4f), correlation %.4f (exact %.4f)\n", axis, sigma, sigmas[axis],
                sigma / sigmas[axis], moments[axis].correlation(), expected_correlation);
    // 3000 values: the sigma's standard error is 1.3 % (5 % is about four of them); the
    // correlation's is 0.006. A Q32 state, whose decay rounds away, drifts as a random walk
    // instead: 1.18x after these 200 s, 2.6x in the long run.
    EXPECT_NEAR(sigma / sigmas[axis], 1, 0.05) << axis;
    EXPECT_NEAR(moments[axis].correlation(), expected_correlation, 0.03) << axis;
  }
}

// The output filter: the white term is the mean of the last L draws, so its variance is
// sigma^2 / L and its lag-h correlation (L - h) / L.
TEST(OutputFilter, MovingAverageVarianceAndLags) {
  constexpr std::uint32_t kRate = 100;
  const double density = 0.01;  // per-draw sigma 0.1
  for (std::uint8_t length : {std::uint8_t{1}, std::uint8_t{3}}) {
    SensorErrors errors;
    for (auto& axis : errors.axes) {
      axis.white_noise_density = q32(density);
      axis.white_filter_samples = length;
    }
    SensorErrorModel model;
    model.configure(errors, kWhiteNoise, kRate, Xoshiro256(3), 1);
    const std::array<Q32, 3> zero{};
    std::vector<double> y;
    for (int k = 0; k < 300000; ++k) y.push_back(si(model.apply(zero, zero, Q32{})[0]));
    auto lag = [&](std::size_t h) {
      double total = 0;
      for (std::size_t k = h; k < y.size(); ++k) total += y[k] * y[k - h];
      return total / static_cast<double>(y.size() - h);
    };
    const double draw_variance = density * density * kRate;
    EXPECT_NEAR(lag(0) / (draw_variance / length), 1, 0.01) << int{length};
    for (std::size_t h = 1; h <= 4; ++h) {
      const double expected = h < length ? static_cast<double>(length - h) / length : 0.0;
      EXPECT_NEAR(lag(h) / lag(0), expected, 0.01) << int{length} << " lag " << h;
    }
  }
}

// Quantization noise Q: the output is the difference of white errors of sigma Q, over dt:
// variance 2 Q^2 rate^2, lag-1 correlation -1/2, none beyond.
TEST(QuantizationNoise, DifferencedWhiteAngleError) {
  constexpr std::uint32_t kRate = 100;
  const double q = 2.5e-5;
  SensorErrors errors;
  for (auto& axis : errors.axes) axis.quantization_noise = q32(q);
  SensorErrorModel model;
  model.configure(errors, kQuantizationNoise, kRate, Xoshiro256(4), 0);
  const std::array<Q32, 3> zero{};
  std::vector<double> y;
  double angle = 0;
  for (int k = 0; k < 300000; ++k) {
    y.push_back(si(model.apply(zero, zero, Q32{})[1]));
    angle += y.back() / kRate;
  }
  auto lag = [&](std::size_t h) {
    double total = 0;
    for (std::size_t k = h; k < y.size(); ++k) total += y[k] * y[k - h];
    return total / static_cast<double>(y.size() - h);
  };
  EXPECT_NEAR(lag(0) / (2 * q * q * kRate * kRate), 1, 0.01);
  EXPECT_NEAR(lag(1) / lag(0), -0.5, 0.01);
  EXPECT_NEAR(lag(2) / lag(0), 0, 0.01);
  // The integrated output stays within a few Q of zero (it is white, not a walk).
  EXPECT_LT(std::fabs(angle), 6 * q * std::sqrt(2.0));
  // Without the term's bit: nothing.
  SensorErrorModel off;
  off.configure(errors, kWhiteNoise, kRate, Xoshiro256(4), 0);
  EXPECT_EQ(off.apply(zero, zero, Q32{})[1].raw(), 0);
}

// A sinusoid: amplitude and frequency from a DFT of the output; phases over seeds spread
// over the circle (the mean resultant length of 200 uniform phases is about 0.06).
TEST(SinusoidTerm, AmplitudeFrequencyAndRandomPhase) {
  constexpr std::uint32_t kRate = 100;
  const double amplitude = 0.0063, frequency = 19.72;
  SensorErrors errors;
  for (auto& axis : errors.axes) axis.sinusoids[1] = {q32(amplitude), q32(frequency)};
  const std::array<Q32, 3> zero{};
  std::complex<double> resultant = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    SensorErrorModel model;
    model.configure(errors, kSinusoids, kRate, Xoshiro256(seed), 0);
    const int n = seed == 1 ? 100000 : 1;
    std::complex<double> dft = 0, below = 0, above = 0;
    double first = 0;
    for (int k = 0; k < n; ++k) {
      const double y = si(model.apply(zero, zero, Q32{})[2]);
      if (k == 0) first = y;
      const double t = static_cast<double>(k) / kRate;
      dft += y * std::exp(std::complex<double>(0, -2 * M_PI * frequency * t));
      below += y * std::exp(std::complex<double>(0, -2 * M_PI * (frequency - 0.05) * t));
      above += y * std::exp(std::complex<double>(0, -2 * M_PI * (frequency + 0.05) * t));
    }
    if (seed == 1) {
      EXPECT_NEAR(2 * std::abs(dft) / n / amplitude, 1, 1e-3);
      EXPECT_LT(std::abs(below), 0.01 * std::abs(dft));
      EXPECT_LT(std::abs(above), 0.01 * std::abs(dft));
    }
    resultant += std::polar(1.0, std::asin(std::clamp(first / amplitude, -1.0, 1.0)));
    EXPECT_LE(std::fabs(first), amplitude * (1 + 1e-6));
  }
  // asin folds the phase into [-pi/2, pi/2]: uniform phases give a mean cos of 2/pi, a mean sin of 0.
  EXPECT_NEAR(resultant.real() / 200, 2 / M_PI, 0.1);
  EXPECT_NEAR(resultant.imag() / 200, 0, 0.1);
  // Above half the output rate: refused.
  errors.axes[0].sinusoids[0] = {q32(0.001), q32(50)};
  EXPECT_STREQ(SensorErrorModel::invalid(errors, kRate), "a sinusoid's frequency must be below half the output rate");
}

// A narrow-band oscillation: from one long run, the autocovariance at lags 0-7 against its
// closed form sigma^2 phi^k cos(2 pi f k dt) (variance within 3 %, each normalized lag within
// 0.02); the x and y axes use the two slots at different frequencies and times.
TEST(OscillationTerm, AutocovarianceIsADecayingCosine) {
  constexpr std::uint32_t kRate = 100;
  const double sigma[2] = {0.0052, 0.0011}, frequency[2] = {19.9, 7.84}, time[2] = {0.18, 2.0};
  SensorErrors errors;
  errors.axes[0].oscillations[0] = {q32(sigma[0]), q32(frequency[0]), q32(time[0])};
  errors.axes[1].oscillations[1] = {q32(sigma[1]), q32(frequency[1]), q32(time[1])};
  SensorErrorModel model;
  model.configure(errors, kOscillations, kRate, Xoshiro256(21), 0);
  constexpr int kLags = 8, kSamples = 1000000;
  std::array<std::array<double, kLags>, 2> sums{};
  std::array<std::array<double, kLags>, 2> history{};
  const std::array<Q32, 3> zero{};
  for (int k = 0; k < kSamples; ++k) {
    const std::array<Q32, 3> out = model.apply(zero, zero, Q32{});
    for (std::size_t axis = 0; axis < 2; ++axis) {
      for (int lag = kLags - 1; lag > 0; --lag)
        history[axis][static_cast<std::size_t>(lag)] = history[axis][static_cast<std::size_t>(lag - 1)];
      history[axis][0] = si(out[axis]);
      if (k < kLags) continue;
      for (std::size_t lag = 0; lag < kLags; ++lag) sums[axis][lag] += history[axis][0] * history[axis][lag];
    }
    EXPECT_EQ(out[2].raw(), 0);
  }
  for (std::size_t axis = 0; axis < 2; ++axis) {
    const double variance = sums[axis][0] / (kSamples - kLags);
    EXPECT_NEAR(variance / (sigma[axis] * sigma[axis]), 1, 0.03) << "axis " << axis;
    const double phi = std::exp(-1.0 / (kRate * time[axis]));
    for (std::size_t lag = 1; lag < kLags; ++lag) {
      const double expected =
          std::pow(phi, static_cast<double>(lag)) * std::cos(2 * M_PI * frequency[axis] * static_cast<double>(lag) / kRate);
      EXPECT_NEAR(sums[axis][lag] / sums[axis][0], expected, 0.02) << "axis " << axis << " lag " << lag;
    }
  }
  errors.axes[2].oscillations[0] = {q32(0.001), q32(50), q32(1)};
  EXPECT_STREQ(SensorErrorModel::invalid(errors, kRate), "an oscillation's frequency must be below half the output rate");
  errors.axes[2].oscillations[0] = {q32(0.001), q32(5), Q32{}};
  EXPECT_STREQ(SensorErrorModel::invalid(errors, kRate), "an oscillation needs a correlation time");
}

// The sensor's own LSB: every output a multiple of it, the rounding error within half of it
// and uniform (variance lsb^2 / 12) when the noise spans several LSBs.
TEST(OutputLsb, RoundsToTheSensorsResolution) {
  constexpr std::uint32_t kRate = 100;
  const double lsb = 0.05 * M_PI / 180;  // the ADIS16405 gyro's 0.05 deg/s
  SensorErrors errors;
  for (auto& axis : errors.axes) axis.white_noise_density = q32(7e-4);
  errors.output_lsb = q32(lsb);
  SensorErrorModel rounded, plain;
  rounded.configure(errors, kWhiteNoise | kQuantization, kRate, Xoshiro256(6), 0);
  plain.configure(errors, kWhiteNoise, kRate, Xoshiro256(6), 0);
  const std::array<Q32, 3> truth{q32(0.1), q32(-0.2), q32(0)};
  double sum2 = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const Q32 a = rounded.apply(truth, truth, Q32{})[0];
    const Q32 b = plain.apply(truth, truth, Q32{})[0];
    ASSERT_EQ(a.raw() % q32(lsb).raw(), 0);
    const double error = si(a) - si(b);
    ASSERT_LE(std::fabs(error), lsb / 2 + 1e-12);
    sum2 += error * error;
  }
  EXPECT_NEAR(sum2 / n / (lsb * lsb / 12), 1, 0.02);
}

// Stream ids: the first six slots are the original successive jumps; a Gauss-Markov term in a
// new slot, or a sinusoid, leaves every other output bit-identical.
TEST(StreamTable, NewTermsMoveNoOtherDraw) {
  Xoshiro256 reference(11);
  for (int j = 0; j <= 18 + 2 * 6 + 0; ++j) reference.jump();  // accel (sensor 1), axis 2, white: id 30
  SensorErrors errors;
  for (auto& axis : errors.axes) axis.white_noise_density = q32(0.01);
  SensorErrorModel model;
  model.configure(errors, kWhiteNoise, 200, Xoshiro256(11), 1);
  const std::array<Q32, 3> zero{};
  const Q32 expected =
      multiply<32>(multiply<32>(q32(0.01), Q32::from_raw(static_cast<std::int64_t>(isqrt(static_cast<UInt128>(200) << 64)))),
                   standard_normal(reference));
  EXPECT_EQ(model.apply(zero, zero, Q32{})[2].raw(), expected.raw());

  ImuConfig config = config_from_profile(*find_profile("course"));
  config.encoding = Encoding::Fd;
  config.gyro.axes[0].bias_instability[0] = {q32(1e-4), q32(100)};
  ImuEmulator base_imu, added_imu;
  ASSERT_EQ(base_imu.configure(config), ConfigError::None);
  ImuConfig added = config;
  added.gyro.axes[0].bias_instability[4] = {q32(2e-4), q32(10)};  // slot 7: a new stream id
  added.gyro.axes[1].sinusoids[0] = {q32(1e-3), q32(3)};
  added.accel.axes[2].quantization_noise = q32(1e-4);
  added.accel.axes[2].oscillations[1] = {q32(1e-3), q32(20), q32(0.2)};  // slot 13: ids of the third group
  added.accel.axes[2].sinusoids[3] = {q32(2e-3), q32(0.5)};              // slot 15
  ASSERT_EQ(added_imu.configure(added), ConfigError::None);
  StepOutput a, b;
  bool any_difference = false;
  for (int k = 0; k < 2000; ++k) {
    base_imu.step(a);
    added_imu.step(b);
    EXPECT_EQ(a.gyro_bias.instability[0][0], b.gyro_bias.instability[0][0]);
    EXPECT_EQ(a.gyro_bias.random_walk, b.gyro_bias.random_walk);
    EXPECT_EQ(a.sample.gyro_fs_q31[2], b.sample.gyro_fs_q31[2]);
    EXPECT_EQ(a.sample.accel_fs_q31[0], b.sample.accel_fs_q31[0]);
    EXPECT_EQ(a.sample.accel_fs_q31[1], b.sample.accel_fs_q31[1]);
    any_difference = any_difference || a.sample.gyro_fs_q31[0] != b.sample.gyro_fs_q31[0] ||
                     a.sample.gyro_fs_q31[1] != b.sample.gyro_fs_q31[1] || a.sample.accel_fs_q31[2] != b.sample.accel_fs_q31[2];
  }
  EXPECT_TRUE(any_difference);
}

// Sinusoids 2 and 3 (for lines a twin keeps beside its fitted sinusoids) take slots 14 and 15:
// sinusoid 3 of gyro y draws its phase from stream id 2 * 36 + 6 + 3 = 81, the seed's
// generator jumped 82 times, and its first output is A sin(phase).
TEST(StreamTable, LaterSinusoidsTakeTheSlotsAfterTheOscillations) {
  EXPECT_EQ(sinusoid_slot(0), 9U);
  EXPECT_EQ(sinusoid_slot(1), 10U);
  EXPECT_EQ(sinusoid_slot(2), 14U);
  EXPECT_EQ(sinusoid_slot(3), 15U);
  EXPECT_EQ(stream_id(0, 1, sinusoid_slot(3)), 81U);
  Xoshiro256 reference(5);
  for (int j = 0; j <= 81; ++j) reference.jump();
  const double phase = static_cast<double>(reference.next()) / 18446744073709551616.0;
  const double amplitude = 0.004;
  SensorErrors errors;
  errors.axes[1].sinusoids[3] = {q32(amplitude), q32(2.5)};
  SensorErrorModel model;
  ASSERT_EQ(SensorErrorModel::invalid(errors, 100, kSinusoids), nullptr);
  model.configure(errors, kSinusoids, 100, Xoshiro256(5), 0);
  const std::array<Q32, 3> zero{};
  const std::array<Q32, 3> first = model.apply(zero, zero, Q32{});
  EXPECT_NEAR(si(first[1]), amplitude * std::sin(2 * M_PI * phase), 1e-6 * amplitude);
  EXPECT_EQ(first[0].raw(), 0);
  // Four sinusoids on every axis fit the default stream pool beside white noise.
  for (auto& axis : errors.axes) {
    axis.white_noise_density = q32(0.01);
    for (std::size_t k = 0; k < kMaxSinusoids; ++k) axis.sinusoids[k] = {q32(1e-3), q32(1.0 + static_cast<double>(k))};
  }
  EXPECT_EQ(SensorErrorModel::invalid(errors, 100, kSinusoids | kWhiteNoise), nullptr);
}

}  // namespace
}  // namespace vimu::firmware
