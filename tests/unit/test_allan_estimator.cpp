// The streaming Allan estimator against brute-force textbook estimators on random integers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <random>
#include <vector>

#include "reference/previous_streaming_allan.hpp"
#include "vimu/host/allan/streaming_allan.hpp"

namespace vimu::host::allan {
namespace {

// Textbook overlapping AVAR from the raw series (cluster averages), every k, or every
// `stride`-th k; and the non-overlapping one (adjacent, disjoint clusters).
long double brute_force(const std::vector<std::int64_t>& y, std::uint64_t m, std::uint64_t stride, bool overlapping) {
  long double sum = 0;
  std::uint64_t terms = 0;
  const std::uint64_t step = overlapping ? stride : m;
  for (std::uint64_t k = 0; k + 2 * m <= y.size(); k += step) {
    long double first = 0, second = 0;
    for (std::uint64_t i = 0; i < m; ++i) {
      first += static_cast<long double>(y[k + i]);
      second += static_cast<long double>(y[k + m + i]);
    }
    const long double difference = (second - first) / static_cast<long double>(m);
    sum += difference * difference;
    ++terms;
  }
  return terms == 0 ? 0 : sum / (2 * static_cast<long double>(terms));
}

std::vector<std::int64_t> random_series(std::size_t n, unsigned seed, std::int64_t amplitude) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::int64_t> value(-amplitude, amplitude);
  std::vector<std::int64_t> y(n);
  std::int64_t walk = 0;
  for (auto& v : y) {
    walk += value(rng) / 64;
    v = value(rng) + walk;
  }
  return y;
}

void expect_matches(const StreamingAllan& estimator, const std::vector<std::int64_t>& y, bool check_stride) {
  const auto estimates = estimator.estimates();
  ASSERT_FALSE(estimates.empty());
  for (const auto& e : estimates) {
    const long double overlapping = brute_force(y, e.cluster_size, check_stride ? e.stride : 1, true);
    EXPECT_LE(std::fabs(e.avar_overlapping / overlapping - 1), 1e-12L) << "m " << e.cluster_size;
    if (e.terms_nonoverlapping > 0) {
      const long double nonoverlapping = brute_force(y, e.cluster_size, 1, false);
      EXPECT_LE(std::fabs(e.avar_nonoverlapping / nonoverlapping - 1), 1e-12L) << "m " << e.cluster_size;
    }
    EXPECT_EQ(e.terms_nonoverlapping, y.size() / e.cluster_size - 1);
  }
}

TEST(StreamingAllan, FullyOverlappingEqualsBruteForce) {
  const auto y = random_series(8000, 1, 1 << 30);
  StreamingAllan estimator({8, kFullyOverlapping});
  estimator.push(y.data(), y.size());
  expect_matches(estimator, y, false);
  const auto estimates = estimator.estimates();
  EXPECT_EQ(estimates.front().cluster_size, 1U);
  EXPECT_EQ(estimates.back().cluster_size * 2 <= y.size(), true);
  EXPECT_GT(estimates.back().cluster_size * 4, y.size() / 2);  // levels reach the largest the data supports
  for (const auto& e : estimates) EXPECT_EQ(e.terms_overlapping, y.size() - 2 * e.cluster_size + 1);
}

TEST(StreamingAllan, DecimatedEqualsBruteForceOnTheSameGrid) {
  const auto y = random_series(60000, 2, 1 << 20);
  StreamingAllan estimator({8, 16});  // small R so that many strides and rings are exercised
  // Push in uneven pieces: block boundaries must not matter.
  std::size_t offset = 0;
  for (std::size_t piece : {1UL, 7UL, 4096UL, 5000UL, 3UL}) {
    estimator.push(y.data() + offset, piece);
    offset += piece;
  }
  estimator.push(y.data() + offset, y.size() - offset);
  expect_matches(estimator, y, true);
  bool saw_long_stride = false;
  for (const auto& e : estimator.estimates()) {
    EXPECT_LE(e.stride * 16, e.cluster_size < 32 ? 16 : e.cluster_size);  // evaluated at least every m / R
    EXPECT_EQ(e.cluster_size % e.stride, 0U);
    saw_long_stride = saw_long_stride || e.stride >= 64;
  }
  EXPECT_TRUE(saw_long_stride);
}

TEST(StreamingAllan, LevelsAreLogSpacedAtTheRequestedDensity) {
  const auto y = random_series(1 << 16, 3, 1000);
  StreamingAllan estimator({8, 64});
  estimator.push(y.data(), y.size());
  const auto estimates = estimator.estimates();
  int octave_levels = 0;
  for (const auto& e : estimates) octave_levels += (e.cluster_size >= 1024 && e.cluster_size < 2048) ? 1 : 0;
  EXPECT_GE(octave_levels, 8);
  for (std::size_t i = 1; i < estimates.size(); ++i) EXPECT_GT(estimates[i].cluster_size, estimates[i - 1].cluster_size);
}

}  // namespace

// The vectorized estimator (64-bit lanes when every second difference is narrow, one grid per
// stride) against the previous one kept verbatim in tests/unit/reference: every level's sums,
// bit for bit, on series that take the narrow path, the wide path, and switch between them,
// pushed in uneven chunks.
namespace {

std::vector<std::int64_t> mixed_series(std::size_t n, unsigned seed, std::int64_t amplitude, double spike_probability) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, static_cast<double>(amplitude));
  std::bernoulli_distribution spike(spike_probability);
  std::vector<std::int64_t> y(n);
  double walk = 0;
  for (auto& v : y) {
    walk += noise(rng) / 100;
    v = static_cast<std::int64_t>(noise(rng) + walk);
    if (spike(rng)) v += std::int64_t{1} << 50;  // d beyond 48 bits for a while
  }
  return y;
}

void expect_same_as_previous(const std::vector<std::int64_t>& y, EstimatorOptions options, unsigned chunk_seed) {
  StreamingAllan current(options);
  tests::previous::PreviousStreamingAllan previous(options);
  std::mt19937 rng(chunk_seed);
  std::uniform_int_distribution<std::size_t> chunk(1, 3000);
  for (std::size_t at = 0; at < y.size();) {
    const std::size_t n = std::min(chunk(rng) % 7 == 0 ? std::size_t{1} : chunk(rng), y.size() - at);
    current.push(y.data() + at, n);
    previous.push(y.data() + at, n);
    at += n;
  }
  const auto a = current.estimates();
  const auto b = previous.estimates();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 10U);
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("level " + std::to_string(i) + " m " + std::to_string(b[i].cluster_size));
    EXPECT_EQ(a[i].cluster_size, b[i].cluster_size);
    EXPECT_EQ(a[i].stride, b[i].stride);
    EXPECT_EQ(a[i].terms_overlapping, b[i].terms_overlapping);
    EXPECT_EQ(a[i].terms_nonoverlapping, b[i].terms_nonoverlapping);
    EXPECT_EQ(a[i].avar_overlapping, b[i].avar_overlapping);
    EXPECT_EQ(a[i].avar_nonoverlapping, b[i].avar_nonoverlapping);
  }
}

}  // namespace

TEST(StreamingAllan, EqualsThePreviousEstimatorBitForBit) {
  struct Case {
    std::int64_t amplitude;
    double spikes;
  };
  // Narrow throughout (IMU LSB noise), beyond 26 bits throughout (split), and narrow with
  // stretches beyond 48 bits (wide).
  const Case cases[] = {{3000, 0.0}, {std::int64_t{1} << 33, 0.0}, {3000, 2e-5}};
  unsigned seed = 1;
  for (const Case& c : cases) {
    const auto y = mixed_series(300000, seed, c.amplitude, c.spikes);
    for (const EstimatorOptions options :
         {EstimatorOptions{8, 64}, EstimatorOptions{8, 16}, EstimatorOptions{3, 1}, EstimatorOptions{1, 4}, EstimatorOptions{8, 4096}}) {
      SCOPED_TRACE("amplitude " + std::to_string(c.amplitude) + " R " + std::to_string(options.overlap));
      expect_same_as_previous(y, options, seed++);
    }
  }
  const auto short_series = mixed_series(20000, 99, 3000, 1e-3);
  expect_same_as_previous(short_series, {8, kFullyOverlapping}, 7);
}

}  // namespace vimu::host::allan
