// The error model's noise over a 2 h static run at 200 Hz (label: statistics): white
// per-sample sigma and bias-walk step sigma within 1 % of N sqrt(rate) and K sqrt(dt); the
// overlapping Allan deviation (brute force here) inside its confidence band of the exact
// discrete-time theory for >= 95 % of (axis, octave tau) points at 99 % and all at 99.9 %.
//
// The band: AVAR_hat is a quadratic form of Gaussians; with c(h) the covariance of the
// second differences d_k at lag h, its equivalent degrees of freedom are
// edf = M^2 c(0)^2 / sum_{|h|<M} (M - |h|) c(h)^2 (M terms), and AVAR_hat edf / AVAR ~ chi2(edf).
// VIMU_ALLAN_SEEDS=a-b runs seeds a..b (default: seed 1 only) and prints each one's result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "vimu/firmware/imu_emulator.hpp"

namespace vimu::firmware {
namespace {

// Regularized lower incomplete gamma P(a, x): series for x < a + 1, continued fraction above.
double gamma_p(double a, double x) {
  if (x <= 0) return 0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1 / a, sum = term;
    for (int n = 1; n < 10000 && std::fabs(term) > 1e-16 * std::fabs(sum); ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return sum * std::exp(log_prefix);
  }
  // Lentz's continued fraction for Q(a, x).
  double b = x + 1 - a, c = 1e300, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < 1e-300) d = 1e-300;
    c = b + an / c;
    if (std::fabs(c) < 1e-300) c = 1e-300;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1) < 1e-15) break;
  }
  return 1 - std::exp(log_prefix) * h;
}

// Quantile of chi-squared with k (real) degrees of freedom, by bisection on P(k/2, x/2).
double chi2_quantile(double probability, double k) {
  double low = 0, high = std::max(1.0, k) * 20 + 100;
  for (int i = 0; i < 200; ++i) {
    const double mid = (low + high) / 2;
    (gamma_p(k / 2, mid / 2) < probability ? low : high) = mid;
  }
  return (low + high) / 2;
}

// Covariance kernels of d_k = theta[k+2m] - 2 theta[k+m] + theta[k] at lag h (h >= 0):
// white input (unit per-sample variance) and random-walk input (unit step variance).
double white_kernel(long m, long h) {
  if (h <= m) return static_cast<double>(2 * m - 3 * h);
  if (h <= 2 * m) return static_cast<double>(h - 2 * m);
  return 0;
}
double walk_kernel(long m, long h) {
  if (h >= 2 * m) return 0;
  if (m <= 256) {  // exact discrete sum of the tent W(u) W(u + h)
    auto tent = [m](long u) { return u <= 0 || u >= 2 * m ? 0.0 : static_cast<double>(u <= m ? u : 2 * m - u); };
    double sum = 0;
    for (long u = 0; u + h < 2 * m; ++u) sum += tent(u) * tent(u + h);
    return sum;
  }
  // The tent's autocorrelation is the cubic B-spline (relative error O(1 / m^2)).
  const double s = static_cast<double>(h) / static_cast<double>(m);
  const double spline = s <= 1 ? 2.0 / 3 - s * s + s * s * s / 2 : (2 - s) * (2 - s) * (2 - s) / 6;
  return spline * std::pow(static_cast<double>(m), 3);
}

struct BandResult {
  int points = 0;
  int outside99 = 0;
  int outside999 = 0;
  double white_sigma_error = 0;  // worst relative error over the six axes
  double walk_sigma_error = 0;
};

BandResult run_seed(std::uint64_t seed) {
  constexpr std::uint32_t kRate = 200;
  constexpr std::size_t kSamples = 2 * 3600 * kRate;
  ImuConfig config = config_from_profile(*find_profile("course"));
  config.encoding = Encoding::Fd;
  config.seed = seed;
  config.enabled_terms = kAllErrorTerms;
  ImuEmulator imu;
  EXPECT_EQ(imu.configure(config), ConfigError::None);
  const double ranges[2] = {2000 * M_PI / 180, 8 * 9.80665};
  const double white_density[2] = {0.015, 0.019};
  const double walk_density[2] = {5e-5, 5e-4};
  std::vector<std::vector<double>> series(6, std::vector<double>(kSamples));
  std::vector<double> white_sum(6), walk_sum(6);
  std::vector<double> previous_bias(6, 0.0);
  StepOutput out;
  for (std::size_t k = 0; k < kSamples; ++k) {
    imu.step(out);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const double truth[2] = {std::ldexp(static_cast<double>(out.truth.gyro_rad_s[axis].raw()), -32),
                               std::ldexp(static_cast<double>(out.truth.specific_force_m_s2[axis].raw()), -32)};
      const double bias[2] = {std::ldexp(static_cast<double>(out.gyro_bias.total[axis].raw()), -32),
                              std::ldexp(static_cast<double>(out.accel_bias.total[axis].raw()), -32)};
      const double measured[2] = {out.sample.gyro_fs_q31[axis] / 2147483648.0 * ranges[0],
                                  out.sample.accel_fs_q31[axis] / 2147483648.0 * ranges[1]};
      for (int sensor = 0; sensor < 2; ++sensor) {
        const std::size_t s = static_cast<std::size_t>(sensor) * 3 + axis;
        series[s][k] = measured[sensor] - truth[sensor];
        const double white = measured[sensor] - truth[sensor] - bias[sensor];
        white_sum[s] += white * white;
        const double step = bias[sensor] - previous_bias[s];
        walk_sum[s] += step * step;
        previous_bias[s] = bias[sensor];
      }
    }
  }
  BandResult result;
  for (std::size_t s = 0; s < 6; ++s) {
    const int sensor = s < 3 ? 0 : 1;
    const double white_sigma = std::sqrt(white_sum[s] / kSamples);
    const double walk_sigma = std::sqrt(walk_sum[s] / kSamples);
    const double white_expected = white_density[sensor] * std::sqrt(static_cast<double>(kRate));
    const double walk_expected = walk_density[sensor] / std::sqrt(static_cast<double>(kRate));
    result.white_sigma_error = std::max(result.white_sigma_error, std::fabs(white_sigma / white_expected - 1));
    result.walk_sigma_error = std::max(result.walk_sigma_error, std::fabs(walk_sigma / walk_expected - 1));

    // Overlapping AVAR by brute force from cumulative sums, at octave cluster sizes.
    std::vector<long double> theta(kSamples + 1, 0);
    for (std::size_t k = 0; k < kSamples; ++k) theta[k + 1] = theta[k] + series[s][k];
    const double q = walk_expected * walk_expected;
    const double w = white_expected * white_expected;
    for (long m = 1; m <= (1L << 18); m *= 2) {
      const long terms = static_cast<long>(kSamples) - 2 * m;
      long double sum = 0;
      for (long k = 0; k < terms; ++k) {
        const long double d =
            theta[static_cast<std::size_t>(k + 2 * m)] - 2 * theta[static_cast<std::size_t>(k + m)] + theta[static_cast<std::size_t>(k)];
        sum += d * d;
      }
      const double avar = static_cast<double>(sum / (2.0L * m * m * terms));
      // Exact discrete theory: white sigma_d^2 / m plus walk q (2 m^2 + 1) / (6 m).
      const double md = static_cast<double>(m);
      const double theory = w / md + q * (2 * md * md + 1) / (6 * md);
      double c0 = w * white_kernel(m, 0) + q * walk_kernel(m, 0);
      double denominator = 0;
      for (long h = -(2 * m - 1); h <= 2 * m - 1; ++h) {
        const long lag = std::labs(h);
        const double c = w * white_kernel(m, lag) + q * walk_kernel(m, lag);
        denominator += static_cast<double>(terms - lag) * c * c;
      }
      const double edf = static_cast<double>(terms) * static_cast<double>(terms) * c0 * c0 / denominator;
      const double ratio = avar / theory * edf;
      ++result.points;
      if (ratio < chi2_quantile(0.005, edf) || ratio > chi2_quantile(0.995, edf)) ++result.outside99;
      if (ratio < chi2_quantile(0.0005, edf) || ratio > chi2_quantile(0.9995, edf)) ++result.outside999;
    }
  }
  return result;
}

TEST(NoiseStatistics, ChiSquaredQuantilesMatchTables) {
  // Table values: chi2_{0.995}(1) = 7.879, chi2_{0.005}(10) = 2.156, chi2_{0.995}(100) = 140.17.
  EXPECT_NEAR(chi2_quantile(0.995, 1), 7.879, 2e-3);
  EXPECT_NEAR(chi2_quantile(0.005, 10), 2.156, 2e-3);
  EXPECT_NEAR(chi2_quantile(0.995, 100), 140.17, 2e-2);
}

TEST(NoiseStatistics, TwoHoursStaticCourseProfile) {
  std::uint64_t first = 1, last = 1;
  if (const char* seeds = std::getenv("VIMU_ALLAN_SEEDS")) {
    const std::string text(seeds);
    const auto dash = text.find('-');
    first = std::stoull(text.substr(0, dash));
    last = dash == std::string::npos ? first : std::stoull(text.substr(dash + 1));
  }
  for (std::uint64_t seed = first; seed <= last; ++seed) {
    const BandResult r = run_seed(seed);
    std::printf(
        "seed %llu: white sigma error %.3f %%, walk sigma error %.3f %%, Allan points %d, outside 99 %% band %d, "
        "outside 99.9 %% band %d\n",
        static_cast<unsigned long long>(seed), 100 * r.white_sigma_error, 100 * r.walk_sigma_error, r.points, r.outside99, r.outside999);
    EXPECT_LT(r.white_sigma_error, 0.01);
    EXPECT_LT(r.walk_sigma_error, 0.01);
    EXPECT_EQ(r.points, 6 * 19);
    EXPECT_LE(r.outside99, r.points * 5 / 100);
    EXPECT_EQ(r.outside999, 0);
  }
}

}  // namespace
}  // namespace vimu::firmware
