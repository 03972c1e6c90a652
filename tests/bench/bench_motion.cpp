// Google Benchmark: the still detector with its white noise from differences (host/motion),
// per value (6 axes, 200 Hz), on a record that alternates 60 s still and 30 s of motion.
// Run: build/release/tests/bench/bench_motion   (goal: <= 50 ns per value)
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "vimu/host/motion/still_detector.hpp"

namespace {

constexpr std::size_t kChannels = 6;
constexpr std::size_t kSamples = 200 * 900;  // 15 min

const std::vector<std::array<std::int64_t, kChannels>>& record() {
  static const std::vector<std::array<std::int64_t, kChannels>> data = [] {
    std::mt19937_64 rng(1);
    std::normal_distribution<double> noise(0.0, 3000.0);
    std::vector<std::array<std::int64_t, kChannels>> r(kSamples);
    for (std::size_t k = 0; k < kSamples; ++k) {
      const double t = static_cast<double>(k) / 200;
      const double motion = std::fmod(t, 90.0) >= 60 ? 2e5 * std::sin(t) : 0.0;
      for (std::size_t c = 0; c < kChannels; ++c) r[k][c] = std::llround(noise(rng) + motion);
    }
    return r;
  }();
  return data;
}

void BM_StillDetectorAndDifferences(benchmark::State& state) {
  const auto& r = record();
  std::uint64_t still = 0;
  for (auto _ : state) {
    vimu::host::motion::StillDetector detector(
        kChannels, 200, {}, {}, [&](const std::int64_t*, std::uint64_t) { ++still; }, [] {});
    for (const auto& s : r) detector.push(s.data());
    detector.finish();
    benchmark::DoNotOptimize(detector.difference_noise(0).estimate(0.005, 1.0));
    state.counters["state_bytes"] = static_cast<double>(detector.state_bytes());
  }
  benchmark::DoNotOptimize(still);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kSamples * kChannels));
}
BENCHMARK(BM_StillDetectorAndDifferences)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
