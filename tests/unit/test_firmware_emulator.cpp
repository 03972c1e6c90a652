// The emulated IMU against closed forms: the course trajectory vs a double-precision
// reference (Eigen rotations), each error term with a test that fails without it,
// streams, determinism, the truth feed and the INFO schedule.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/firmware/motion/truth_feed.hpp"
#include "vimu/protocol/classic_assembler.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::firmware {
namespace {

double si(Q32 value) { return std::ldexp(static_cast<double>(value.raw()), -32); }
Q32 q32(double value) { return Q32::from_raw(std::llround(std::ldexp(value, 32))); }
Q62 q62(double value) { return Q62::from_raw(std::llround(std::ldexp(value, 62))); }

struct CourseReference {
  Eigen::Vector3d gyro, specific_force, position, velocity;
  Eigen::Quaterniond orientation;
};

// vio_data_simulation's course, written out in double precision with Eigen.
CourseReference course_reference(double t) {
  const double k = M_PI / 10;
  CourseReference ref;
  ref.position = {15 * std::cos(k * t) + 5, 20 * std::sin(k * t) + 5, std::sin(10 * k * t) + 5};
  ref.velocity = {-15 * k * std::sin(k * t), 20 * k * std::cos(k * t), 10 * k * std::cos(10 * k * t)};
  const Eigen::Vector3d acceleration(-15 * k * k * std::cos(k * t), -20 * k * k * std::sin(k * t), -100 * k * k * std::sin(10 * k * t));
  const double roll = 0.1 * std::cos(t), pitch = 0.2 * std::sin(t), yaw = k * t;
  const Eigen::Vector3d euler_rates(-0.1 * std::sin(t), 0.2 * std::cos(t), k);
  const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  Eigen::Matrix3d rates_to_body;
  rates_to_body << 1, 0, -std::sin(pitch), 0, std::cos(roll), std::cos(pitch) * std::sin(roll), 0, -std::sin(roll),
      std::cos(pitch) * std::cos(roll);
  ref.gyro = rates_to_body * euler_rates;
  ref.specific_force = rotation.transpose() * (acceleration - Eigen::Vector3d(0, 0, -9.81));
  ref.orientation = Eigen::Quaterniond(rotation);
  return ref;
}

ImuConfig noise_free(MotionKind motion, Encoding encoding) {
  ImuConfig config = config_from_profile(*find_profile("course"));
  config.motion = motion;
  config.encoding = encoding;
  config.enabled_terms = kQuantization | kSaturation;
  return config;
}

std::vector<StepOutput> run(const ImuConfig& config, std::size_t samples) {
  ImuEmulator imu;
  EXPECT_EQ(imu.configure(config), ConfigError::None);
  std::vector<StepOutput> out(samples);
  for (auto& o : out) EXPECT_EQ(imu.step(o), StepResult::Ok);
  return out;
}

TEST(CourseTrajectory, SixteenBitOutputWithinOneLsbOfReference) {
  const ImuConfig config = noise_free(MotionKind::Course, Encoding::Classic);
  const auto out = run(config, 20 * 200);
  const double gyro_lsb = 2000 * M_PI / 180 / 32768;
  const double accel_lsb = 8 * 9.80665 / 32768;
  double worst = 0, sum_squares = 0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const CourseReference ref = course_reference(static_cast<double>(k) / 200);
    for (int axis = 0; axis < 3; ++axis) {
      const double gyro_lsbs = out[k].sample.gyro_fs_q31[static_cast<std::size_t>(axis)] / 65536.0;
      const double accel_lsbs = out[k].sample.accel_fs_q31[static_cast<std::size_t>(axis)] / 65536.0;
      for (double error : {gyro_lsbs - ref.gyro[axis] / gyro_lsb, accel_lsbs - ref.specific_force[axis] / accel_lsb}) {
        worst = std::max(worst, std::fabs(error));
        sum_squares += error * error;
        ++count;
      }
    }
  }
  const double rms = std::sqrt(sum_squares / static_cast<double>(count));
  RecordProperty("max_lsb", std::to_string(worst));
  RecordProperty("rms_lsb", std::to_string(rms));
  EXPECT_LE(worst, 1.0);
  EXPECT_LE(rms, 0.3);
  EXPECT_GT(rms, 0.2);  // quantization alone gives 1/sqrt(12) = 0.289: the output really is 16-bit
}

TEST(CourseTrajectory, ThirtyTwoBitOutputWithinMicroFullScale) {
  const auto out = run(noise_free(MotionKind::Course, Encoding::Fd), 20 * 200);
  const double gyro_range = 2000 * M_PI / 180, accel_range = 8 * 9.80665;
  double worst_gyro = 0, worst_accel = 0, worst_position = 0, worst_quaternion = 0, worst_velocity = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const CourseReference ref = course_reference(static_cast<double>(k) / 200);
    const auto& o = out[k];
    for (int axis = 0; axis < 3; ++axis) {
      const auto i = static_cast<std::size_t>(axis);
      worst_gyro = std::max(worst_gyro, std::fabs(o.sample.gyro_fs_q31[i] / 2147483648.0 * gyro_range - ref.gyro[axis]));
      worst_accel = std::max(worst_accel, std::fabs(o.sample.accel_fs_q31[i] / 2147483648.0 * accel_range - ref.specific_force[axis]));
      worst_position = std::max(worst_position, std::fabs(si(o.truth.position_m[i]) - ref.position[axis]));
      worst_velocity = std::max(worst_velocity, std::fabs(si(o.truth.velocity_m_s[i]) - ref.velocity[axis]));
    }
    const Eigen::Quaterniond q(std::ldexp(static_cast<double>(o.truth.orientation_wxyz[0].raw()), -62),
                               std::ldexp(static_cast<double>(o.truth.orientation_wxyz[1].raw()), -62),
                               std::ldexp(static_cast<double>(o.truth.orientation_wxyz[2].raw()), -62),
                               std::ldexp(static_cast<double>(o.truth.orientation_wxyz[3].raw()), -62));
    worst_quaternion = std::max(worst_quaternion,
                                std::min((q.coeffs() - ref.orientation.coeffs()).norm(), (q.coeffs() + ref.orientation.coeffs()).norm()));
  }
  EXPECT_LE(worst_gyro, 1e-6 * gyro_range);
  EXPECT_LE(worst_accel, 1e-6 * accel_range);
  // Binary angles resolve 2^-32 turn (1.5e-9 rad): 3e-8 m on the 20 m radius.
  EXPECT_LE(worst_position, 1e-7);
  EXPECT_LE(worst_velocity, 1e-8);
  EXPECT_LE(worst_quaternion, 1e-8);
}

TEST(ErrorTerms, SaturationClampsAndFlags) {
  ImuConfig config = noise_free(MotionKind::Static, Encoding::Fd);
  config.accel_full_scale_g = 1;  // 1 g range, gravity 9.81 > 9.80665: the z axis saturates
  auto out = run(config, 3);
  EXPECT_EQ(out[0].sample.accel_fs_q31[2], INT32_MAX);
  EXPECT_TRUE(out[0].sample.status & protocol::kStatusAccelSaturated);
  EXPECT_FALSE(out[0].sample.status & protocol::kStatusGyroSaturated);
  config.enabled_terms &= ~static_cast<std::uint32_t>(kSaturation);
  out = run(config, 3);
  EXPECT_FALSE(out[0].sample.status & protocol::kStatusAccelSaturated);  // no flag without the term
}

TEST(ErrorTerms, QuantizationRoundsToTheSixteenBitLsb) {
  ImuConfig config = noise_free(MotionKind::Course, Encoding::Classic);
  auto quantized = run(config, 400);
  config.enabled_terms &= ~static_cast<std::uint32_t>(kQuantization);
  config.encoding = Encoding::Fd;  // 32-bit values
  auto fine = run(config, 400);
  std::size_t off_grid = 0;
  for (std::size_t k = 0; k < quantized.size(); ++k) {
    for (std::size_t axis = 0; axis < 3; ++axis) {
      EXPECT_EQ(quantized[k].sample.gyro_fs_q31[axis] % 65536, 0);
      const double expected = std::round(fine[k].sample.gyro_fs_q31[axis] / 65536.0);
      EXPECT_EQ(quantized[k].sample.gyro_fs_q31[axis] / 65536, static_cast<std::int32_t>(expected));
      off_grid += fine[k].sample.gyro_fs_q31[axis] % 65536 != 0 ? 1U : 0U;
    }
  }
  EXPECT_GT(off_grid, 1000U);  // without the term the values are not on the 16-bit grid
}

// Classic without the quantization term: the wire still rounds to 16 bits, but each sample
// carries the previous one's rounding error, so every running sum (an integrated angle or
// velocity) stays within half an LSB of the 32-bit values'. Plain rounding drifts: the noise-free
// course integrated from classic frames ended 2.87 m off after 60 s, from the
// carried ones 0.05 m.
TEST(ErrorTerms, WithoutQuantizationTheClassicWireCarriesItsRoundingError) {
  ImuConfig config = noise_free(MotionKind::Course, Encoding::Classic);
  config.enabled_terms &= ~static_cast<std::uint32_t>(kQuantization);
  const auto carried = run(config, 12000);
  config.encoding = Encoding::Fd;
  const auto fine = run(config, 12000);
  std::array<double, 6> sum_carried{}, sum_fine{}, sum_rounded{};
  double worst_carried = 0, worst_rounded = 0;
  for (std::size_t k = 0; k < carried.size(); ++k) {
    for (std::size_t axis = 0; axis < 6; ++axis) {
      const std::int32_t c = axis < 3 ? carried[k].sample.gyro_fs_q31[axis] : carried[k].sample.accel_fs_q31[axis - 3];
      const std::int32_t f = axis < 3 ? fine[k].sample.gyro_fs_q31[axis] : fine[k].sample.accel_fs_q31[axis - 3];
      ASSERT_EQ(c % 65536, 0);
      EXPECT_LE(std::abs(c / 65536.0 - f / 65536.0), 1.0);  // each value within one LSB
      sum_carried[axis] += c / 65536.0;
      sum_fine[axis] += f / 65536.0;
      sum_rounded[axis] += std::round(f / 65536.0);
      worst_carried = std::max(worst_carried, std::fabs(sum_carried[axis] - sum_fine[axis]));
      worst_rounded = std::max(worst_rounded, std::fabs(sum_rounded[axis] - sum_fine[axis]));
    }
  }
  // Half an LSB, plus what the 32-bit reference's own rounding (half of 2^-16 LSB) adds up to.
  EXPECT_LE(worst_carried, 0.5 + static_cast<double>(carried.size()) * 0.5 / 65536);
  EXPECT_GT(worst_rounded, 20.0);  // what plain rounding of a noise-free signal accumulates
}

// Static, level: truth accel (0, 0, g), gyro 0. With misalignment and scale factor the
// measurement is M * truth exactly.
TEST(ErrorTerms, ScaleFactorAndMisalignmentApplyTheMatrix) {
  ImuConfig config = noise_free(MotionKind::Static, Encoding::Fd);
  config.enabled_terms |= kScaleMisalignment;
  config.attitude = {q32(0.3), q32(-0.2), q32(1.0)};
  config.accel.scale_factor_ppm = {1000, -2000, 500};
  config.accel.misalignment[0][1] = q62(2e-3);
  config.accel.misalignment[0][2] = q62(-1e-3);
  config.accel.misalignment[2][0] = q62(3e-3);
  const auto out = run(config, 1);
  const auto& truth = out[0].truth.specific_force_m_s2;
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m(0, 0) += 1e-3;
  m(1, 1) -= 2e-3;
  m(2, 2) += 5e-4;
  m(0, 1) = 2e-3;
  m(0, 2) = -1e-3;
  m(2, 0) = 3e-3;
  const Eigen::Vector3d expected = m * Eigen::Vector3d(si(truth[0]), si(truth[1]), si(truth[2]));
  const double range = 8 * 9.80665;
  for (int axis = 0; axis < 3; ++axis) {
    const double measured = out[0].sample.accel_fs_q31[static_cast<std::size_t>(axis)] / 2147483648.0 * range;
    EXPECT_NEAR(measured, expected[axis], 1e-7) << axis;
    EXPECT_GT(std::fabs(expected[axis] - si(truth[static_cast<std::size_t>(axis)])), 1e-3);  // the term is visible
  }
}

TEST(ErrorTerms, GSensitivityCouplesSpecificForceIntoGyro) {
  ImuConfig config = noise_free(MotionKind::Static, Encoding::Fd);
  config.enabled_terms |= kGSensitivity;
  config.gyro.g_sensitivity[1][2] = q62(1e-3);  // gyro y sees 1e-3 rad/s per m/s^2 of z force
  const auto out = run(config, 1);
  EXPECT_NEAR(out[0].sample.gyro_fs_q31[1] / 2147483648.0 * (2000 * M_PI / 180), 9.81e-3, 1e-8);
  EXPECT_EQ(out[0].sample.gyro_fs_q31[0], 0);
}

TEST(ErrorTerms, ClockDriftStretchesSensorTime) {
  ImuConfig config = noise_free(MotionKind::Static, Encoding::Fd);
  config.enabled_terms |= kClockDrift;
  config.clock_drift_ppm = q32(100);
  config.sensor_time_offset_ns = 123456789;
  ImuEmulator imu;
  ASSERT_EQ(imu.configure(config), ConfigError::None);
  StepOutput out;
  for (int k = 0; k <= 200000; ++k) imu.step(out);  // 1000 s
  EXPECT_EQ(out.truth.time_ns, 1000000000000LL);
  EXPECT_EQ(static_cast<std::int64_t>(out.sample.sensor_time_ns), 123456789 + 1000000000000LL + 100000000LL);
  config.enabled_terms &= ~static_cast<std::uint32_t>(kClockDrift);
  ASSERT_EQ(imu.configure(config), ConfigError::None);
  EXPECT_EQ(imu.sensor_time_ns(1000000000000LL), 123456789 + 1000000000000LL);
}

TEST(ErrorTerms, TemperatureWarmUpDrivesBias) {
  ImuConfig config = noise_free(MotionKind::Static, Encoding::Fd);
  config.enabled_terms |= kTemperatureBias;
  config.temperature = {Q32::from_int(15), Q32::from_int(45), Q32::from_int(100), Q32::from_int(25)};
  for (auto& axis : config.gyro.axes) axis.bias_per_degc = q32(1e-4);
  const auto out = run(config, 200 * 100 + 1);
  const double t100 = si(out.back().temperature_degc);
  EXPECT_NEAR(t100, 45 - 30 * std::exp(-1.0), 1e-6);  // one time constant in
  EXPECT_NEAR(si(out.front().temperature_degc), 15, 1e-9);
  EXPECT_NEAR(si(out.back().gyro_bias.total[0]), 1e-4 * (t100 - 25), 1e-9);
  EXPECT_EQ(out.back().sample.temperature_degc_q8, static_cast<std::int16_t>(std::lround(t100 * 256)));
}

TEST(ErrorTerms, TurnOnBiasIsASeededConstant) {
  ImuConfig config = noise_free(MotionKind::Static, Encoding::Fd);
  config.enabled_terms |= kTurnOnBias;
  for (auto& axis : config.gyro.axes) {
    axis.turn_on_bias_sigma = q32(0.01);
    axis.turn_on_bias_offset = q32(0.02);
  }
  const auto a = run(config, 50);
  EXPECT_EQ(a.front().gyro_bias.turn_on, a.back().gyro_bias.turn_on);
  EXPECT_NE(si(a.front().gyro_bias.turn_on[0]), 0.02);
  EXPECT_NEAR(si(a.front().gyro_bias.turn_on[0]), 0.02, 0.06);
  config.seed = 2;
  const auto b = run(config, 1);
  EXPECT_NE(a.front().gyro_bias.turn_on, b.front().gyro_bias.turn_on);
}

TEST(Streams, ChangingOneTermLeavesOtherDrawsUnchanged) {
  ImuConfig config = config_from_profile(*find_profile("course"));
  config.encoding = Encoding::Fd;  // 32-bit output: the walk's effect is far above one LSB
  const auto base = run(config, 500);
  config.gyro.axes[1].white_noise_density = q32(0.05);
  const auto changed = run(config, 500);
  for (std::size_t k = 0; k < base.size(); ++k) {
    EXPECT_EQ(base[k].sample.accel_fs_q31, changed[k].sample.accel_fs_q31);
    EXPECT_EQ(base[k].gyro_bias.random_walk, changed[k].gyro_bias.random_walk);
    EXPECT_EQ(base[k].sample.gyro_fs_q31[0], changed[k].sample.gyro_fs_q31[0]);
  }
  EXPECT_NE(base[10].sample.gyro_fs_q31[1], changed[10].sample.gyro_fs_q31[1]);
  config.enabled_terms &= ~static_cast<std::uint32_t>(kBiasRandomWalk);  // switching a term off
  const auto without_walk = run(config, 500);
  for (std::size_t k = 0; k < base.size(); ++k) {
    EXPECT_EQ(without_walk[k].sample.status, changed[k].sample.status);
  }
  // The white noise draws of accel are unchanged: output differs only by the walk state.
  const double accel_range = 8 * 9.80665;
  for (std::size_t k = 0; k < base.size(); k += 50) {
    const double difference = (changed[k].sample.accel_fs_q31[0] - without_walk[k].sample.accel_fs_q31[0]) / 2147483648.0 * accel_range;
    EXPECT_NEAR(difference, si(changed[k].accel_bias.random_walk[0]), 1e-7);
  }
}

TEST(Determinism, SameSeedSameBytes) {
  ImuConfig config = config_from_profile(*find_profile("euroc-adis16448"));
  config.motion = MotionKind::Course;
  const auto a = run(config, 1000);
  const auto b = run(config, 1000);
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].frame_count, b[k].frame_count);
    for (std::size_t f = 0; f < a[k].frame_count; ++f) EXPECT_EQ(a[k].frames[f].data, b[k].frames[f].data);
  }
  config.seed = 99;
  const auto c = run(config, 10);
  EXPECT_NE(a[5].sample.gyro_fs_q31, c[5].sample.gyro_fs_q31);
}

// A board that writes no truth file skips the pose; what it sends must not change.
TEST(Determinism, TheTruthPoseChangesNoFrame) {
  ImuConfig config = config_from_profile(*find_profile("course"));
  config.motion = MotionKind::Course;
  config.encoding = Encoding::Serial;
  const auto with_pose = run(config, 600);
  config.truth_pose = false;
  const auto without = run(config, 600);
  for (std::size_t k = 0; k < with_pose.size(); ++k) {
    ASSERT_TRUE(with_pose[k].truth.has_pose);
    ASSERT_FALSE(without[k].truth.has_pose);
    ASSERT_EQ(with_pose[k].serial_size, without[k].serial_size);
    for (std::size_t i = 0; i < with_pose[k].serial_size; ++i) ASSERT_EQ(with_pose[k].serial_bytes[i], without[k].serial_bytes[i]) << k;
    EXPECT_EQ(with_pose[k].truth.gyro_rad_s, without[k].truth.gyro_rad_s);
    EXPECT_EQ(with_pose[k].truth.specific_force_m_s2, without[k].truth.specific_force_m_s2);
  }
  EXPECT_EQ(config_hash(config), [&] {
    config.truth_pose = true;
    return config_hash(config);
  }());
}

TEST(InfoSchedule, ByCountAndDecodable) {
  ImuConfig config = config_from_profile(*find_profile("bmi088"));
  config.node = 6;
  const auto out = run(config, 401);
  protocol::classic::Assembler assembler(6);
  std::size_t info_steps = 0;
  protocol::DeviceInfo info;
  std::uint8_t pages = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].info_sent, k % 200 == 0);
    info_steps += out[k].info_sent ? 1U : 0U;
    std::size_t samples = 0;
    for (std::size_t f = 0; f < out[k].frame_count; ++f) {
      EXPECT_EQ(assembler.push(out[k].frames[f]), protocol::FrameVerdict::Accepted);
      protocol::StreamEvent event;
      while (assembler.pop(event)) {
        if (event.kind == protocol::StreamEventKind::Info) {
          pages = static_cast<std::uint8_t>(pages | protocol::classic::merge_info_page(event.frame, info));
          continue;
        }
        ASSERT_EQ(event.kind, protocol::StreamEventKind::Sample);
        EXPECT_EQ(event.sample.counter, k % 256);
        EXPECT_EQ(event.sample.gyro_fs_q31, out[k].sample.gyro_fs_q31);  // 16-bit values pass the wire exactly
        ++samples;
      }
    }
    EXPECT_EQ(samples, 1U);
  }
  EXPECT_EQ(info_steps, 3U);
  ASSERT_EQ(pages, 7U);
  EXPECT_EQ(info.accel_full_scale_g, 24);
  EXPECT_EQ(info.config_hash, config_hash(config));
}

TEST(SerialEncoding, StepWritesDecodablePackets) {
  ImuConfig config = config_from_profile(*find_profile("course"));
  config.encoding = Encoding::Serial;
  const auto out = run(config, 3);
  protocol::serial::Decoder decoder;
  protocol::fd::Assembler assembler(0);
  int samples = 0, infos = 0;
  for (const auto& o : out) {
    for (std::size_t i = 0; i < o.serial_size; ++i) {
      protocol::CanFrame frame;
      protocol::StreamEvent event;
      if (decoder.push(o.serial_bytes[i], frame) && assembler.push(frame) == protocol::FrameVerdict::Accepted && assembler.pop(event)) {
        if (event.kind == protocol::StreamEventKind::Info) {
          ++infos;
          continue;
        }
        EXPECT_EQ(event.sample, o.sample);
        ++samples;
      }
    }
  }
  EXPECT_EQ(samples, 3);
  EXPECT_EQ(infos, 1);
}

TEST(TruthFeed, UnderrunHoldsOrStops) {
  TruthFeed<8> feed;
  TruthSample sample;
  sample.gyro_rad_s = {q32(0.5), q32(0), q32(0)};
  ASSERT_TRUE(feed.push(sample));
  for (int i = 0; i < 7; ++i) EXPECT_TRUE(feed.push(sample));
  EXPECT_FALSE(feed.push(sample));  // full
  ImuConfig config = noise_free(MotionKind::Feed, Encoding::Fd);
  ImuEmulator imu;
  ASSERT_EQ(imu.configure(config), ConfigError::None);
  StepOutput out;
  TruthSample fed;
  ASSERT_TRUE(feed.pop(fed));
  EXPECT_EQ(imu.step(out, &fed), StepResult::Ok);
  EXPECT_NEAR(out.sample.gyro_fs_q31[0] / 2147483648.0 * (2000 * M_PI / 180), 0.5, 1e-8);
  EXPECT_EQ(imu.step(out, nullptr), StepResult::Ok);  // hold
  EXPECT_NEAR(out.sample.gyro_fs_q31[0] / 2147483648.0 * (2000 * M_PI / 180), 0.5, 1e-8);
  EXPECT_EQ(out.truth.time_ns, 5000000);
  EXPECT_EQ(imu.feed_underruns(), 1U);
  config.underrun = UnderrunPolicy::FlagAndStop;
  ASSERT_EQ(imu.configure(config), ConfigError::None);
  EXPECT_EQ(imu.step(out, nullptr), StepResult::Ok);
  EXPECT_TRUE(out.sample.status & protocol::kStatusFault);
  EXPECT_EQ(imu.step(out, &fed), StepResult::Stopped);
}

TEST(Configuration, RejectsImpossibleValues) {
  ImuEmulator imu;
  ImuConfig config = config_from_profile(default_profile());
  config.rate_hz = 0;
  EXPECT_EQ(imu.configure(config), ConfigError::ZeroRate);
  config = config_from_profile(default_profile());
  config.node = 16;
  EXPECT_EQ(imu.configure(config), ConfigError::BadNode);
  config = config_from_profile(default_profile());
  config.bus_base = 0x105;
  EXPECT_EQ(imu.configure(config), ConfigError::BadBusBase);
  config = config_from_profile(default_profile());
  config.gyro.axes[0].white_noise_density = q32(-1);
  EXPECT_EQ(imu.configure(config), ConfigError::BadErrorModel);
  EXPECT_STREQ(imu.error_detail(), "noise parameters must not be negative");
  config = config_from_profile(default_profile());
  config.accel_full_scale_g = 0;
  EXPECT_EQ(imu.configure(config), ConfigError::ZeroRange);
  EXPECT_STRNE(describe(ConfigError::BadNode), "unknown configuration error");
}

// The budget: 10 KiB per IMU (8,448 bytes with six Gauss-Markov terms, two sinusoids and two
// narrow-band oscillations per axis, most of it the 84 pre-jumped random streams).
TEST(StateSize, UnderTenKibPerImu) {
  RecordProperty("bytes", std::to_string(sizeof(ImuEmulator)));
  std::printf("sizeof(ImuEmulator) = %zu bytes\n", sizeof(ImuEmulator));
  EXPECT_LT(sizeof(ImuEmulator), 10240U);
}

}  // namespace
}  // namespace vimu::firmware

namespace vimu::firmware {
namespace {

TEST(SyncIn, AMarkedEdgeFlagsExactlyTheNextSample) {
  ImuConfig config = config_from_profile(*find_profile("course"));
  ImuEmulator imu;
  ASSERT_EQ(imu.configure(config), ConfigError::None);
  StepOutput out;
  std::vector<bool> flagged;
  for (int k = 0; k < 10; ++k) {
    if (k == 3 || k == 7) imu.mark_sync_in();
    if (k == 7) imu.mark_sync_in();  // two edges before one sample: still one flag
    imu.step(out);
    flagged.push_back((out.sample.status & protocol::kStatusSyncInSeen) != 0);
  }
  const std::vector<bool> expected = {false, false, false, true, false, false, false, true, false, false};
  EXPECT_EQ(flagged, expected);
}

}  // namespace
}  // namespace vimu::firmware
