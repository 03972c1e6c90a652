// Google Benchmark: streaming Allan estimator throughput (values per second) at 8 levels per
// octave, R = 64, on the 8.64 M values of a 2 h, 200 Hz, 6-axis record.
// Run: build/release/tests/bench/bench_allan
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "vimu/host/allan/streaming_allan.hpp"

namespace {

const std::vector<std::int64_t>& values() {
  static const std::vector<std::int64_t> data = [] {
    std::mt19937_64 rng(1);
    std::normal_distribution<double> noise(0.0, 3000.0);
    std::vector<std::int64_t> v(8640000 / 6);
    for (auto& x : v) x = static_cast<std::int64_t>(noise(rng));
    return v;
  }();
  return data;
}

void BM_SixAxesTwoHours(benchmark::State& state) {
  const auto& axis = values();
  for (auto _ : state) {
    std::size_t bytes = 0;
    for (int a = 0; a < 6; ++a) {
      vimu::host::allan::StreamingAllan estimator({8, static_cast<std::uint64_t>(state.range(0))});
      estimator.push(axis.data(), axis.size());
      bytes += estimator.state_bytes();
      benchmark::DoNotOptimize(estimator.estimates());
    }
    state.counters["state_bytes_6_axes"] = static_cast<double>(bytes);
  }
  state.SetItemsProcessed(state.iterations() * 8640000);
}

}  // namespace

BENCHMARK(BM_SixAxesTwoHours)->Arg(64)->Arg(16)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
