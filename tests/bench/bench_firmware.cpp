// Google Benchmark: time per 6-axis sample of the emulated IMU with every error term on,
// including the wire framing and CRCs. Run: build/release/tests/bench/bench_firmware
#include <benchmark/benchmark.h>

#include "firmware_config.hpp"
#include "vimu/firmware/math/gaussian.hpp"
#include "vimu/firmware/math/trig.hpp"
#include "vimu/firmware/motion/course_trajectory.hpp"
#include "vimu/protocol/classic.hpp"

namespace {

void step_loop(benchmark::State& state, vimu::firmware::MotionKind motion, vimu::firmware::Encoding encoding, bool truth_pose = false) {
  vimu::firmware::ImuEmulator imu;
  vimu::firmware::ImuConfig config = vimu::bench::everything_on(motion, encoding);
  config.truth_pose = truth_pose;
  if (imu.configure(config) != vimu::firmware::ConfigError::None) {
    state.SkipWithError("configuration refused");
    return;
  }
  vimu::firmware::StepOutput out;
  for (auto _ : state) {
    imu.step(out);
    benchmark::DoNotOptimize(out.frames[out.frame_count - 1].data[0]);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_StaticClassic(benchmark::State& state) { step_loop(state, vimu::firmware::MotionKind::Static, vimu::firmware::Encoding::Classic); }
void BM_CourseClassic(benchmark::State& state) { step_loop(state, vimu::firmware::MotionKind::Course, vimu::firmware::Encoding::Classic); }
// The same with the truth's pose computed too (vimu emulate --truth, vimu synth --course).
void BM_CourseClassicWithTruthPose(benchmark::State& state) {
  step_loop(state, vimu::firmware::MotionKind::Course, vimu::firmware::Encoding::Classic, true);
}
void BM_StaticFd(benchmark::State& state) { step_loop(state, vimu::firmware::MotionKind::Static, vimu::firmware::Encoding::Fd); }
void BM_StaticSerial(benchmark::State& state) { step_loop(state, vimu::firmware::MotionKind::Static, vimu::firmware::Encoding::Serial); }

void BM_GaussianDraw(benchmark::State& state) {
  vimu::firmware::Xoshiro256 rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(vimu::firmware::standard_normal(rng));
  state.SetItemsProcessed(state.iterations());
}

// Two emulators stepped alternately, per step: the same time as one emulator's means the step
// is not waiting on its own dependency chains (the other's work would fill them).
void BM_CourseClassicTwoInterleaved(benchmark::State& state) {
  vimu::firmware::ImuConfig config = vimu::bench::everything_on(vimu::firmware::MotionKind::Course, vimu::firmware::Encoding::Classic);
  static vimu::firmware::ImuEmulator first, second;
  static vimu::firmware::StepOutput first_out, second_out;
  const bool configured = first.configure(config) == vimu::firmware::ConfigError::None;
  config.seed += 1;
  if (!configured || second.configure(config) != vimu::firmware::ConfigError::None) {
    state.SkipWithError("configuration refused");
    return;
  }
  for (auto _ : state) {
    first.step(first_out);
    second.step(second_out);
    benchmark::DoNotOptimize(first_out.frames[0].data[0]);
    benchmark::DoNotOptimize(second_out.frames[0].data[0]);
  }
  state.SetItemsProcessed(2 * state.iterations());
}

// The step's parts alone, on the same configuration: where its time goes (docs/firmware.md).
void BM_PartCourseTruth(benchmark::State& state) {
  const vimu::firmware::CourseTrajectory course;
  vimu::firmware::TruthSample truth;
  std::int64_t time_ns = 0;
  for (auto _ : state) {
    course.at(time_ns, false, truth);
    benchmark::DoNotOptimize(truth.specific_force_m_s2[2]);
    time_ns += 5000000;
  }
  state.SetItemsProcessed(state.iterations());
}

// The course's five sines and cosines alone (the lap, the fast term, the wobble, the roll and the
// pitch), at angles that advance from sample to sample: the trigonometric part of the truth.
// The five angles' steps per 200 Hz sample, in turns (Q32): 1/4000 and 1/400 turn (the lap, the
// fast term), 1/200 rad (the wobble), and small steps for the roll and pitch (which swing within
// 0.1 and 0.2 rad).
constexpr std::array<std::uint32_t, 5> kCourseAngleSteps_q32 = {1073742, 10737418, 3417826, 341783, 683565};

void BM_PartCourseFiveSinCos(benchmark::State& state) {
  std::array<std::uint32_t, 5> turns_q32 = {0, 0, 0, 0, 0};
  for (auto _ : state) {
    for (std::size_t k = 0; k < turns_q32.size(); ++k) {
      benchmark::DoNotOptimize(vimu::firmware::sin_cos(vimu::firmware::BinaryAngle{turns_q32[k]}));
      turns_q32[k] += kCourseAngleSteps_q32[k];
    }
  }
  state.SetItemsProcessed(state.iterations());
}

// Both sensors' error models (every term on), as step() runs them.
void BM_PartErrorModels(benchmark::State& state) {
  const vimu::firmware::ImuConfig config =
      vimu::bench::everything_on(vimu::firmware::MotionKind::Course, vimu::firmware::Encoding::Classic);
  const vimu::firmware::Xoshiro256 seeded(config.seed);
  vimu::firmware::SensorErrorModel gyro, accel;
  gyro.configure(config.gyro, config.enabled_terms, config.rate_hz, seeded, 0);
  accel.configure(config.accel, config.enabled_terms & ~static_cast<std::uint32_t>(vimu::firmware::kGSensitivity), config.rate_hz, seeded,
                  1);
  const std::array<vimu::firmware::Q32, 3> rate = {vimu::firmware::Q32::from_ratio(1, 10), vimu::firmware::Q32{},
                                                   vimu::firmware::Q32::from_ratio(3, 10)};
  const std::array<vimu::firmware::Q32, 3> force = {vimu::firmware::Q32{}, vimu::firmware::Q32::from_ratio(1, 2),
                                                    vimu::firmware::Q32::from_ratio(981, 100)};
  for (auto _ : state) {
    benchmark::DoNotOptimize(gyro.apply(rate, force, vimu::firmware::Q32::from_int(5)));
    benchmark::DoNotOptimize(accel.apply(force, force, vimu::firmware::Q32::from_int(5)));
  }
  state.SetItemsProcessed(state.iterations());
}

// 18 streams as the error models have them (white noise, random walk and bias instability on 6
// axes, each its own stream), one value of `draw` from each per iteration.
// The streams one jump apart, from `generator` (left after the last jump).
std::array<vimu::firmware::Xoshiro256, 18> eighteen_streams(vimu::firmware::Xoshiro256& generator) {
  std::array<vimu::firmware::Xoshiro256, 18> streams;
  for (auto& stream : streams) {
    generator.jump();
    stream = generator;
  }
  return streams;
}

template <typename Draw>
void eighteen_streams_loop(benchmark::State& state, Draw draw) {
  vimu::firmware::Xoshiro256 generator(1);
  std::array<vimu::firmware::Xoshiro256, 18> streams = eighteen_streams(generator);
  for (auto _ : state) {
    for (auto& stream : streams) benchmark::DoNotOptimize(draw(stream));
  }
  state.SetItemsProcessed(state.iterations());
}

// The 18 normal draws of a sample, without the arithmetic around them.
void BM_PartEighteenDraws(benchmark::State& state) {
  eighteen_streams_loop(state, [](vimu::firmware::Xoshiro256& stream) { return vimu::firmware::standard_normal(stream); });
}

// The same streams' generator steps alone (xoshiro256++, no normal transform): a floor of the
// draws, which the output is defined by.
void BM_PartEighteenGeneratorSteps(benchmark::State& state) {
  eighteen_streams_loop(state, [](vimu::firmware::Xoshiro256& stream) { return stream.next(); });
}

void BM_PartClassicFraming(benchmark::State& state) {
  vimu::protocol::SampleRecord sample{};
  sample.gyro_fs_q31 = {123 << 16, -456 << 16, 789 << 16};
  sample.accel_fs_q31 = {-1000 << 16, 2000 << 16, 30000 << 16};
  vimu::protocol::classic::SampleFrames frames;
  for (auto _ : state) {
    vimu::protocol::classic::encode_sample(sample, 0x100, 1, frames);
    benchmark::DoNotOptimize(frames[2].data[7]);
    ++sample.counter;
  }
  state.SetItemsProcessed(state.iterations());
}

// A floor under the course sample: only the arithmetic its output is defined by, all
// of it independent (the most favourable case for the core), none of the sums, saturation tests,
// state updates, reports or bookkeeping. Per iteration:
// - the 18 normal draws, each from its own stream (as BM_PartEighteenDraws);
// - the five sines and cosines of the truth (as BM_PartCourseFiveSinCos);
// - 102 signed 64 x 64 -> 128 products, 86 of them rounded to 64 bits (add, add with carry,
//   double shift); the other 16 are divisions by a constant or by the rate (a high word) or summed
//   with others before one rounding, and here cost their high word. Counted in the
//   code: the truth 44 products / 35 roundings (seconds_from_ns 2/0, turns<20> 1/0, three angles
//   3/3, the acceleration 6/6, roll, pitch and their rates 4/4, the rotation 14/14, the body
//   rates 5/5, world_to_body 9/3); the step 11/8 (temperature 1/1, true_time_ns 2/0, sensor time
//   1/1, the six outputs 6/6, the INFO check 1/0); the error models 47/43 (the matrices' non-zero
//   entries 11/7, and per axis the walk 1, the Gauss-Markov term 3 and the temperature and white
//   noise 1 each: 36/36);
// - the three classic frames with their CRCs (as BM_PartClassicFraming).
// This file is built with the benchmarks' flags (vector registers allowed), not the firmware's.
void BM_FloorRequiredArithmetic(benchmark::State& state) {
  constexpr std::size_t kProducts = 102, kRounded = 86;
  vimu::firmware::Xoshiro256 generator(1);
  std::array<vimu::firmware::Xoshiro256, 18> streams = eighteen_streams(generator);
  std::array<std::int64_t, kProducts> left{}, right{};
  for (std::size_t i = 0; i < kProducts; ++i) {
    left[i] = static_cast<std::int64_t>(generator.next() >> 2U);
    right[i] = static_cast<std::int64_t>(generator.next() >> 2U);
  }
  std::array<std::uint32_t, 5> turns_q32 = {0, 0, 0, 0, 0};
  vimu::protocol::SampleRecord sample{};
  vimu::protocol::classic::SampleFrames frames;
  for (auto _ : state) {
    std::uint64_t mix = 0;
    for (auto& stream : streams) mix ^= static_cast<std::uint64_t>(vimu::firmware::standard_normal(stream).raw());
    for (std::size_t k = 0; k < turns_q32.size(); ++k) {
      const vimu::firmware::SinCos value = vimu::firmware::sin_cos(vimu::firmware::BinaryAngle{turns_q32[k]});
      mix ^= static_cast<std::uint64_t>(value.sin.raw() ^ value.cos.raw());
      turns_q32[k] += kCourseAngleSteps_q32[k];
    }
    std::uint64_t even = 0, odd = 0;  // two chains of xors, so that they do not bound the loop
    for (std::size_t i = 0; i < kRounded; i += 2) {
      even ^= static_cast<std::uint64_t>(vimu::firmware::round_shift(vimu::firmware::wide_product(left[i], right[i]), 62));
      odd ^= static_cast<std::uint64_t>(vimu::firmware::round_shift(vimu::firmware::wide_product(left[i + 1], right[i + 1]), 62));
    }
    for (std::size_t i = kRounded; i < kProducts; ++i) {
      even ^= static_cast<std::uint64_t>(vimu::firmware::wide_product(left[i], right[i]) >> 64);
    }
    sample.gyro_fs_q31[0] = static_cast<std::int32_t>(mix ^ even ^ odd);
    ++sample.counter;
    vimu::protocol::classic::encode_sample(sample, 0x100, 1, frames);
    benchmark::DoNotOptimize(frames[2].data[7]);
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_StaticClassic);
BENCHMARK(BM_CourseClassic);
BENCHMARK(BM_CourseClassicWithTruthPose);
BENCHMARK(BM_CourseClassicTwoInterleaved);
BENCHMARK(BM_StaticFd);
BENCHMARK(BM_StaticSerial);
BENCHMARK(BM_GaussianDraw);
BENCHMARK(BM_PartCourseTruth);
BENCHMARK(BM_PartCourseFiveSinCos);
BENCHMARK(BM_PartErrorModels);
BENCHMARK(BM_PartEighteenDraws);
BENCHMARK(BM_PartEighteenGeneratorSteps);
BENCHMARK(BM_PartClassicFraming);
BENCHMARK(BM_FloorRequiredArithmetic);
BENCHMARK_MAIN();
