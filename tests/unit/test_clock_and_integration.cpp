// Strapdown integration against a closed-form trajectory (constant
// rotation about a fixed axis, a sinusoidal world acceleration): the error ratios when the
// step halves show each method's order; static alignment against a known attitude.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "vimu/host/integration/strapdown.hpp"

namespace vimu::host {
namespace {

// Closed form: q(t) = exp(u w t); world acceleration a(t) = (cos t, sin 2t, cos 3t / 2).
struct Closed {
  Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 2).normalized();
  double rate = 0.7;
  Eigen::Vector3d gravity{0, 0, -9.81};
  Eigen::Vector3d v0{1, -0.5, 0.2};
  Eigen::Quaterniond q(double t) const { return integration::quaternion_exp(axis * rate * t); }
  Eigen::Vector3d accel_world(double t) const { return {std::cos(t), std::sin(2 * t), 0.5 * std::cos(3 * t)}; }
  Eigen::Vector3d velocity(double t) const { return v0 + Eigen::Vector3d(std::sin(t), (1 - std::cos(2 * t)) / 2, std::sin(3 * t) / 6); }
  Eigen::Vector3d position(double t) const {
    return v0 * t + Eigen::Vector3d(1 - std::cos(t), t / 2 - std::sin(2 * t) / 4, (1 - std::cos(3 * t)) / 18);
  }
  integration::ImuValue imu(double t) const { return {axis * rate, q(t).conjugate() * (accel_world(t) - gravity)}; }
};

double position_error(integration::Method method, double dt, double duration) {
  const Closed c;
  integration::NavState s;
  s.velocity_m_s = c.v0;
  const integration::ImuSignal signal = [&c](double t) { return c.imu(t); };
  const int steps = static_cast<int>(std::llround(duration / dt));
  for (int i = 0; i < steps; ++i) s = integration::step(method, s, signal, i * dt, dt, c.gravity);
  return (s.position_m - c.position(duration)).norm() + (s.velocity_m_s - c.velocity(duration)).norm() +
         s.orientation.angularDistance(c.q(duration));
}

TEST(Strapdown, EachMethodConvergesAtItsOrder) {
  // Error ratio for dt -> dt / 2: about 2^order.
  const struct {
    integration::Method method;
    double low, high;
  } cases[] = {{integration::Method::Euler, 1.8, 2.2}, {integration::Method::Midpoint, 3.6, 4.4}, {integration::Method::Rk4, 14, 18}};
  for (const auto& c : cases) {
    const double coarse = position_error(c.method, 0.02, 10), fine = position_error(c.method, 0.01, 10);
    std::printf("%s: error %.3g at 20 ms, %.3g at 10 ms, ratio %.2f\n", integration::method_name(c.method), coarse, fine, coarse / fine);
    EXPECT_GT(coarse / fine, c.low) << integration::method_name(c.method) << " " << coarse << " " << fine;
    EXPECT_LT(coarse / fine, c.high) << integration::method_name(c.method);
  }
  EXPECT_LT(position_error(integration::Method::Rk4, 0.005, 10), 1e-7);
}

TEST(Strapdown, SampledRk4BeatsEulerAndMidpointOnTheSameSamples) {
  const Closed c;
  double errors[3];
  for (int m = 0; m < 3; ++m) {
    integration::SampledIntegrator integrator(static_cast<integration::Method>(m), c.gravity);
    integration::NavState initial;
    initial.velocity_m_s = c.v0;
    integrator.reset(initial);
    for (int k = 0; k <= 2000; ++k) {  // 200 Hz for 10 s
      integrator.add({k * 5'000'000LL, c.imu(k * 0.005)});
    }
    errors[m] = (integrator.state().position_m - c.position(10)).norm();
  }
  EXPECT_LT(errors[1], errors[0] / 10);  // midpoint vs Euler
  EXPECT_LT(errors[2], errors[1] / 10);  // RK4 (quadratic between samples) vs midpoint
}

// Sampled data: Euler and midpoint keep orders 1 and 2; RK4, reading between samples from the
// quadratic through three of them, reaches order 3 (a linear reconstruction would cap it at 2).
TEST(Strapdown, SampledMethodsConvergeAtTheirOrders) {
  const Closed c;
  auto sampled_error = [&c](integration::Method method, int rate_hz) {
    integration::SampledIntegrator integrator(method, c.gravity);
    integration::NavState initial;
    initial.velocity_m_s = c.v0;
    integrator.reset(initial);
    const std::int64_t period_ns = 1'000'000'000LL / rate_hz;
    for (std::int64_t k = 0; k <= 10LL * rate_hz; ++k) integrator.add({k * period_ns, c.imu(static_cast<double>(k * period_ns) * 1e-9)});
    return (integrator.state().position_m - c.position(10)).norm();
  };
  const struct {
    integration::Method method;
    double low, high;
  } cases[] = {{integration::Method::Euler, 1.8, 2.2}, {integration::Method::Midpoint, 3.6, 4.4}, {integration::Method::Rk4, 7.0, 9.0}};
  for (const auto& m : cases) {
    const double coarse = sampled_error(m.method, 100), fine = sampled_error(m.method, 200);
    std::printf("sampled %s: error %.3g at 100 Hz, %.3g at 200 Hz, ratio %.2f\n", integration::method_name(m.method), coarse, fine,
                coarse / fine);
    EXPECT_GT(coarse / fine, m.low) << integration::method_name(m.method);
    EXPECT_LT(coarse / fine, m.high) << integration::method_name(m.method);
  }
}

TEST(StaticAlignment, RecoversRollPitchAndGyroBias) {
  const Eigen::Quaterniond attitude = Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX());
  std::mt19937_64 random(2);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<integration::ImuValue> samples;
  const Eigen::Vector3d bias(0.01, -0.02, 0.005);
  for (int i = 0; i < 2000; ++i) {
    integration::ImuValue v;
    v.accel_m_s2 = attitude.conjugate() * Eigen::Vector3d(0, 0, 9.81) + Eigen::Vector3d(noise(random), noise(random), noise(random));
    v.gyro_rad_s = bias + Eigen::Vector3d(noise(random), noise(random), noise(random));
    samples.push_back(v);
  }
  const integration::StaticAlignment a = integration::align_static(samples);
  EXPECT_LT(a.orientation.angularDistance(attitude), 1e-3);
  EXPECT_LT((a.gyro_bias_rad_s - bias).norm(), 1e-3);
  EXPECT_NEAR(a.gravity_m_s2, 9.81, 1e-3);
}

}  // namespace
}  // namespace vimu::host

#include "vimu/host/signal_checks.hpp"

namespace vimu::host {
namespace {

TEST(SignalChecks, CountsPlantedFaultsAndNothingInPureNoise) {
  std::mt19937_64 random(8);
  std::normal_distribution<double> noise(0, 0.2);
  SignalChecks checks;
  ImuSample s;
  int planted_spikes = 0, planted_repeats = 0;
  for (int k = 0; k < 100000; ++k) {
    s.sensor_time_ns = k * 5'000'000LL;
    s.host_time_ns = s.sensor_time_ns;
    s.receive_time_ns = s.host_time_ns + ((k / 1000) % 7 == 3 && k % 1000 < 5 ? 30'000'000 : 100'000);  // late runs
    const Eigen::Vector3d previous_gyro = s.gyro_rad_s;
    s.gyro_rad_s = {noise(random), noise(random), noise(random)};
    s.accel_m_s2 = {noise(random), noise(random), 9.81 + noise(random)};
    if (k % 997 == 500) {
      s.accel_m_s2.z() += 5.0;  // a spike of 25 sigma
      ++planted_spikes;
    }
    if (k % 1511 == 700) {
      s.gyro_rad_s.y() = previous_gyro.y();  // stuck for one sample
      ++planted_repeats;
    }
    checks.add(s);
  }
  const SignalCheckCounts& c = checks.counts();
  EXPECT_EQ(c.spikes[5], static_cast<std::uint64_t>(planted_spikes));
  EXPECT_EQ(c.repeats[1], static_cast<std::uint64_t>(planted_repeats));
  for (std::size_t axis = 0; axis < 6; ++axis) {
    if (axis != 5) {
      EXPECT_EQ(c.spikes[axis], 0U) << axis;
    }
    if (axis != 1) {
      EXPECT_EQ(c.repeats[axis], 0U) << axis;
    }
  }
  EXPECT_EQ(c.late_episodes, 14U);  // blocks 3, 10, 17, ... of 1000 samples: 14 runs of 5
  EXPECT_EQ(c.late_samples, 70U);
}

}  // namespace
}  // namespace vimu::host
