// host/motion/outlier_screen: planted spikes found at their indices and nothing else, on white
// noise, on motion (a 20 Hz vibration, a step, a fast ramp), on a coarse grid, across gaps;
// every row passed on once, in order, an outlier's far channel as the median of its 7 (a
// brute-force median of the unspiked series here) and every other value as it was.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "vimu/host/motion/outlier_screen.hpp"

namespace vimu::host::motion {
namespace {

constexpr std::size_t kChannels = 3;
constexpr double kSigma = 1000;  // integer units
constexpr std::int64_t kSigmaUnits = 1000;

struct Screened {
  std::vector<std::uint64_t> passed;
  std::vector<std::vector<std::int64_t>> rows;
  std::vector<Outlier> found;
};

// Runs rows through a screen; gaps before the listed row indices.
Screened screen(const std::vector<std::vector<std::int64_t>>& rows, const std::set<std::size_t>& gaps_before = {},
                std::vector<double> floor = std::vector<double>(kChannels, 1.0)) {
  Screened out;
  OutlierScreen s(
      kChannels, floor, {},
      [&](const std::int64_t* values, std::uint64_t index) {
        out.passed.push_back(index);
        out.rows.emplace_back(values, values + kChannels);
      },
      [&](const Outlier& o) { out.found.push_back(o); });
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (gaps_before.count(i) != 0) s.gap();
    s.push(rows[i].data());
  }
  s.finish();
  EXPECT_EQ(s.outliers(), out.found.size());
  return out;
}

template <typename Signal>
std::vector<std::vector<std::int64_t>> series(std::size_t n, Signal signal, std::uint32_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, kSigma);
  std::vector<std::vector<std::int64_t>> rows(n, std::vector<std::int64_t>(kChannels));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < kChannels; ++c) rows[i][c] = std::llround(signal(i, c) + noise(rng));
  }
  return rows;
}

void expect_all_passed(const Screened& s, std::size_t n) {
  std::vector<std::uint64_t> expected;
  for (std::uint64_t i = 0; i < n; ++i) expected.push_back(i);
  EXPECT_EQ(s.passed, expected);
}

TEST(OutlierScreen, WhiteNoiseHasNone) {
  const auto rows = series(300000, [](std::size_t, std::size_t) { return 0.0; });
  const Screened s = screen(rows);
  EXPECT_TRUE(s.found.empty());
  expect_all_passed(s, rows.size());
  EXPECT_EQ(s.rows, rows);
}

TEST(OutlierScreen, SpikesAndABurstAreFoundWhereTheyAreAndReplacedByTheirMedian) {
  const auto clean = series(100000, [](std::size_t, std::size_t) { return 0.0; });
  auto rows = clean;
  const std::vector<std::pair<std::size_t, std::size_t>> spikes = {{0, 0},     {1000, 1},  {4095, 2},  {4096, 2},
                                                                   {50000, 0}, {50001, 0}, {50002, 0}, {99999, 1}};
  for (const auto& [index, channel] : spikes) rows[index][channel] += (index == 1000 ? 1000 : 40) * kSigmaUnits;
  const Screened s = screen(rows);
  std::set<std::uint64_t> found;
  for (const Outlier& o : s.found) found.insert(o.index);
  std::set<std::uint64_t> planted;
  for (const auto& spike : spikes) planted.insert(spike.first);
  EXPECT_EQ(found, planted);
  ASSERT_EQ(s.found.size(), planted.size());
  EXPECT_EQ(s.found[1].channel, 1U);
  EXPECT_EQ(s.found[1].channels, 1U);
  EXPECT_NEAR(s.found[1].sigmas, 1000, 50);
  expect_all_passed(s, rows.size());
  ASSERT_EQ(s.rows.size(), rows.size());
  for (const auto& [index, channel] : spikes) {
    // The median of the window as it came, by sorting: the spikes (up to three) sit at its
    // top, so it is a clean value.
    std::vector<std::int64_t> window;
    for (std::size_t j = index >= 3 ? index - 3 : 0; j < std::min<std::size_t>(rows.size(), index + 4); ++j)
      window.push_back(rows[j][channel]);
    std::sort(window.begin(), window.end());
    EXPECT_EQ(s.rows[index][channel], window[window.size() / 2]) << index;
    for (std::size_t c = 0; c < kChannels; ++c) {
      if (c != channel) {
        EXPECT_EQ(s.rows[index][c], rows[index][c]) << index << " channel " << c;
      }
    }
  }
  for (std::size_t i = 2000; i < 4000; ++i) EXPECT_EQ(s.rows[i], rows[i]);
}

TEST(OutlierScreen, MotionIsNoOutlier) {
  const auto rows = series(200000, [](std::size_t i, std::size_t c) {
    const double t = static_cast<double>(i) / 200;                  // 200 Hz
    if (c == 0) return 100 * kSigma * std::sin(2 * M_PI * 20 * t);  // a 20 Hz vibration
    if (c == 1) return i >= 77777 ? 50 * kSigma : 0.0;              // a step
    return 5 * kSigma * static_cast<double>(i % 20000);             // a fast ramp, then back
  });
  const Screened s = screen(rows);
  // The ramp's return (a 1e5 sigma drop every 20000 rows) is a step too; steps are no spikes.
  EXPECT_TRUE(s.found.empty()) << s.found.size() << " found, the first at " << (s.found.empty() ? 0 : s.found[0].index);
}

TEST(OutlierScreen, ACoarseGridIsNoOutlier) {
  // Noise under one LSB of 16 units: most differences are 0.
  const auto fine = series(100000, [](std::size_t, std::size_t) { return 0.0; });
  std::vector<std::vector<std::int64_t>> rows = fine;
  for (auto& r : rows) {
    for (auto& v : r) v = 16 * std::llround(static_cast<double>(v) / (4 * kSigma));
  }
  EXPECT_TRUE(screen(rows).found.empty());  // no floor given: the grid step is found
}

TEST(OutlierScreen, NothingIsComparedAcrossAGap) {
  auto rows = series(20000, [](std::size_t i, std::size_t) { return i >= 10000 ? 500 * kSigma : 0.0; });
  rows[15000][0] += 1000 * kSigmaUnits;
  const Screened s = screen(rows, {10000, 17000, 17002});  // and a piece of 2 rows: too few to judge
  ASSERT_EQ(s.found.size(), 1U);
  EXPECT_EQ(s.found[0].index, 15000U);
  expect_all_passed(s, rows.size());
}

}  // namespace
}  // namespace vimu::host::motion
