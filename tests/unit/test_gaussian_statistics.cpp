// The integer Gaussian generator's statistics (label: statistics, release build only):
// moments at 10^7 draws within 5 sigma of their sampling error, |z| > 4 within 5 % of
// theory at 10^8 draws, Kolmogorov-Smirnov at 10^6 draws, autocorrelation at lags 1..10.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "vimu/firmware/math/gaussian.hpp"

namespace vimu::firmware {
namespace {

double draw(Xoshiro256& rng) { return std::ldexp(static_cast<double>(standard_normal(rng).raw()), -32); }

TEST(GaussianStatistics, MomentsAtTenMillion) {
  Xoshiro256 rng(20261213);
  const int n = 10'000'000;
  long double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  for (int i = 0; i < n; ++i) {
    const long double z = draw(rng);
    s1 += z;
    s2 += z * z;
    s3 += z * z * z;
    s4 += z * z * z * z;
  }
  const long double mean = s1 / n;
  const long double variance = s2 / n - mean * mean;
  const long double skewness = (s3 / n) / std::pow(variance, 1.5L);
  const long double kurtosis = (s4 / n) / (variance * variance);
  EXPECT_LT(std::fabs(mean), 5 * std::sqrt(1.0L / n));
  EXPECT_LT(std::fabs(variance - 1), 5 * std::sqrt(2.0L / n));
  EXPECT_LT(std::fabs(skewness), 5 * std::sqrt(6.0L / n));
  EXPECT_LT(std::fabs(kurtosis - 3), 5 * std::sqrt(24.0L / n));
}

TEST(GaussianStatistics, TailBeyondFourSigmaAtHundredMillion) {
  Xoshiro256 rng(4444);
  const long n = 100'000'000;
  long beyond = 0;
  for (long i = 0; i < n; ++i) beyond += std::fabs(draw(rng)) > 4.0 ? 1 : 0;
  const double expected = static_cast<double>(n) * std::erfc(4.0 / std::sqrt(2.0));
  EXPECT_NEAR(static_cast<double>(beyond), expected, 0.05 * expected) << beyond << " vs " << expected;
}

TEST(GaussianStatistics, KolmogorovSmirnovAtOneMillion) {
  Xoshiro256 rng(99);
  const std::size_t n = 1'000'000;
  std::vector<double> values(n);
  for (auto& v : values) v = draw(rng);
  std::sort(values.begin(), values.end());
  double d = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double cdf = 0.5 * std::erfc(-values[i] / std::sqrt(2.0));
    d = std::max({d, cdf - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - cdf});
  }
  // sqrt(n) D above 1.95 would reject N(0,1) at the 0.1 % level.
  EXPECT_LT(std::sqrt(static_cast<double>(n)) * d, 1.95);
}

TEST(GaussianStatistics, NoAutocorrelationAtLagsOneToTen) {
  Xoshiro256 rng(31337);
  const std::size_t n = 10'000'000;
  std::vector<double> values(n);
  for (auto& v : values) v = draw(rng);
  for (std::size_t lag = 1; lag <= 10; ++lag) {
    long double sum = 0;
    for (std::size_t i = 0; i + lag < n; ++i) sum += values[i] * values[i + lag];
    const long double correlation = sum / static_cast<long double>(n - lag);
    EXPECT_LT(std::fabs(correlation), 5 / std::sqrt(static_cast<long double>(n))) << "lag " << lag;
  }
}

}  // namespace
}  // namespace vimu::firmware
