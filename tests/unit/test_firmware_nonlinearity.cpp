// The second-order nonlinearity against its closed form, x + k2 x^2 in double, on the moving
// course (every axis sweeps both signs) and static; and the configuration hash: unchanged while
// the term is unset, changed by its value and by its switch once set.
#include <gtest/gtest.h>

#include <cmath>

#include "vimu/firmware/imu_emulator.hpp"

namespace vimu::firmware {
namespace nonlinearity_test {

double si(Q32 value) { return std::ldexp(static_cast<double>(value.raw()), -32); }
Q32 q32(double value) { return Q32::from_raw(std::llround(std::ldexp(value, 32))); }

ImuConfig noise_free_course() {
  ImuConfig config = config_from_profile(*find_profile("course"));
  config.motion = MotionKind::Course;
  config.encoding = Encoding::Fd;
  config.enabled_terms = kSaturation;  // no noise, no rounding beyond the wire's Q31
  return config;
}

struct Worst {
  double gyro = 0, accel = 0;            // |measured - (x + k2 x^2)|
  double gyro_term = 0, accel_term = 0;  // the largest |k2 x^2|
};

Worst compare_with_closed_form(const ImuConfig& config, double gyro_k2, double accel_k2, int samples) {
  ImuEmulator imu;
  EXPECT_EQ(imu.configure(config), ConfigError::None);
  const double gyro_range = config.gyro_full_scale_dps * M_PI / 180, accel_range = config.accel_full_scale_g * 9.80665;
  Worst worst;
  StepOutput out;
  for (int k = 0; k < samples; ++k) {
    EXPECT_EQ(imu.step(out), StepResult::Ok);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const double w = si(out.truth.gyro_rad_s[axis]), f = si(out.truth.specific_force_m_s2[axis]);
      const double gyro = out.sample.gyro_fs_q31[axis] / 2147483648.0 * gyro_range;
      const double accel = out.sample.accel_fs_q31[axis] / 2147483648.0 * accel_range;
      worst.gyro = std::max(worst.gyro, std::fabs(gyro - (w + gyro_k2 * w * w)));
      worst.accel = std::max(worst.accel, std::fabs(accel - (f + accel_k2 * f * f)));
      worst.gyro_term = std::max(worst.gyro_term, std::fabs(gyro_k2 * w * w));
      worst.accel_term = std::max(worst.accel_term, std::fabs(accel_k2 * f * f));
    }
  }
  return worst;
}

TEST(SecondOrderNonlinearity, AddsK2TimesTheSquareOnTheCourse) {
  ImuConfig config = noise_free_course();
  config.enabled_terms |= kNonlinearity;
  const double gyro_k2 = 2 * 0.001 / (2000 * M_PI / 180), accel_k2 = -3e-4;  // 0.1 % of 2000 deg/s; -2.9 mg/g^2
  for (AxisErrors& axis : config.gyro.axes) axis.second_order_nonlinearity = q32(gyro_k2);
  for (AxisErrors& axis : config.accel.axes) axis.second_order_nonlinearity = q32(accel_k2);
  const Worst worst = compare_with_closed_form(config, gyro_k2, accel_k2, 4000);  // 20 s at 200 Hz
  // Within the wire's Q31 of full scale plus Q32 rounding of k2; the term itself is far larger.
  EXPECT_LT(worst.gyro, 5e-8);
  EXPECT_LT(worst.accel, 1e-6);
  EXPECT_GT(worst.gyro_term, 2e-6);  // the course turns at a few tenths of a rad/s
  EXPECT_GT(worst.accel_term, 1e-2);
}

TEST(SecondOrderNonlinearity, OffByItsSwitchOrAtZero) {
  ImuConfig config = noise_free_course();
  for (AxisErrors& axis : config.accel.axes) axis.second_order_nonlinearity = q32(-3e-4);
  const Worst switched_off = compare_with_closed_form(config, 0, 0, 400);
  EXPECT_LT(switched_off.accel, 1e-6);
  config.enabled_terms |= kNonlinearity;
  for (AxisErrors& axis : config.accel.axes) axis.second_order_nonlinearity = Q32{};
  EXPECT_LT(compare_with_closed_form(config, 0, 0, 400).accel, 1e-6);
}

TEST(SecondOrderNonlinearity, EntersTheConfigHashOnlyWhenSet) {
  ImuConfig config = config_from_profile(*find_profile("icm-42688-p"));
  config.enabled_terms = kAllErrorTerms;
  const std::uint32_t unset = config_hash(config);
  config.enabled_terms = kAllErrorTerms & ~static_cast<std::uint32_t>(kNonlinearity);
  EXPECT_EQ(config_hash(config), unset);  // its switch alone does not enter
  config.enabled_terms = kAllErrorTerms;
  config.accel.axes[2].second_order_nonlinearity = q32(1e-4);
  const std::uint32_t set = config_hash(config);
  EXPECT_NE(set, unset);
  config.enabled_terms = kAllErrorTerms & ~static_cast<std::uint32_t>(kNonlinearity);
  EXPECT_NE(config_hash(config), set);
  EXPECT_NE(config_hash(config), unset);
}

}  // namespace nonlinearity_test
}  // namespace vimu::firmware
