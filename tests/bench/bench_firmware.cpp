// Google Benchmark: time per 6-axis sample of the emulated IMU with every error term on,
// including the wire framing and CRCs. Run: build/release/tests/bench/bench_firmware
#include <benchmark/benchmark.h>

#include "firmware_config.hpp"
#include "vimu/firmware/math/gaussian.hpp"

namespace {

void step_loop(benchmark::State& state, vimu::firmware::MotionKind motion, vimu::firmware::Encoding encoding,
               bool truth_pose = false) {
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

}  // namespace

BENCHMARK(BM_StaticClassic);
BENCHMARK(BM_CourseClassic);
BENCHMARK(BM_CourseClassicWithTruthPose);
BENCHMARK(BM_StaticFd);
BENCHMARK(BM_StaticSerial);
BENCHMARK(BM_GaussianDraw);
BENCHMARK_MAIN();
