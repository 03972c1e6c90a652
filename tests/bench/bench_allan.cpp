// Google Benchmark: streaming Allan estimator throughput (values per second) at 8 levels per
// octave, R = 64, on the 8.64 M values of a 2 h, 200 Hz, 6-axis record; and the extended
// model search (host::allan::fit_model) on one channel of a real-sensor-like curve: 1e6
// samples at 100 Hz, 8 cluster sizes per octave, white (filtered) + quantization + three
// Gauss-Markov + two sinusoids + two narrow bands + rounding, with chi-squared scatter (the
// shape of an ADIS16405 accelerometer axis), as `vimu allan` and `--profile-out` search it.
// Run: build/release/tests/bench/bench_allan
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "vimu/host/allan/model_fit.hpp"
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

using vimu::host::allan::Model;
using vimu::host::allan::TauEstimate;
using vimu::host::allan::TermKind;

constexpr double kTau0 = 0.01;

const std::vector<TauEstimate>& real_like_taus() {
  static const std::vector<TauEstimate> taus = [] {
    Model model;
    model.filter_samples = 2;
    model.terms = {{TermKind::Quantization, {1.6e-4, 0}},         {TermKind::White, {4.3e-3, 0}},
                   {TermKind::GaussMarkov, {5.9e-3, 134}},        {TermKind::GaussMarkov, {1.9e-3, 2.4}},
                   {TermKind::GaussMarkov, {4.9e-3, 0.071}},      {TermKind::Sinusoid, {6.7e-3, 9.92}},
                   {TermKind::Sinusoid, {6.8e-3, 2.2e-4}},        {TermKind::Oscillation, {5e-3, 0.562, 2.6e5}},
                   {TermKind::Oscillation, {5.9e-3, 32.1, 0.02}}, {TermKind::Rounding, {0.0327, 0}}};
    std::mt19937_64 rng(3);
    std::vector<TauEstimate> out;
    constexpr double kSamples = 1e6;
    for (double m = 1; m < kSamples / 4; m *= std::pow(2.0, 1.0 / 8)) {
      TauEstimate t;
      t.cluster_size = static_cast<std::uint64_t>(std::llround(m));
      if (!out.empty() && out.back().cluster_size == t.cluster_size) continue;
      t.tau_s = static_cast<double>(t.cluster_size) * kTau0;
      t.edf = std::max(2.0, 1.5 * kSamples / static_cast<double>(t.cluster_size));
      std::chi_squared_distribution<double> scatter(t.edf);
      t.avar = model.avar(t.cluster_size, kTau0) * scatter(rng) / t.edf;
      t.avar_low = t.avar * std::max(0.05, 1 - 2 * std::sqrt(2 / t.edf));
      t.avar_high = t.avar * (1 + 2 * std::sqrt(2 / t.edf));
      out.push_back(t);
    }
    return out;
  }();
  return taus;
}

// Arg 0: `vimu allan`'s search (every term kind); 1: a twin's (finite-state terms, up to 4
// Gauss-Markov, the record's LSB as rounding).
void BM_ModelSearch(benchmark::State& state) {
  vimu::host::allan::ModelFitOptions options;
  if (state.range(0) == 1) {
    options.finite_state_only = true;
    options.max_gauss_markov = 4;
    options.rounding_lsb = 0.0327;
    options.model_error_floor = 0.003;
  }
  std::size_t terms = 0;
  for (auto _ : state) {
    const vimu::host::allan::ModelFit fit = vimu::host::allan::fit_model(real_like_taus(), kTau0, options);
    terms = fit.terms.size();
    benchmark::DoNotOptimize(fit.fit_avar.data());
  }
  state.counters["taus"] = static_cast<double>(real_like_taus().size());
  state.counters["terms_found"] = static_cast<double>(terms);
}

}  // namespace

BENCHMARK(BM_SixAxesTwoHours)->Arg(64)->Arg(16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ModelSearch)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
