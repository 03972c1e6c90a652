#include "vimu/host/motion/difference_noise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vimu/host/allan/chi_squared.hpp"

namespace vimu::host::motion {
namespace {

// The estimators are linear in the mean squares: x = w2 E2 + w3 E3.
struct Weights {
  double w2, w3;
};
constexpr Weights kWhiteAlone{0, 1.0 / 20};  // a = E3 / 20 (no Q)
constexpr Weights kWhitePair{3.5, -1};       // a = 3.5 E2 - E3
constexpr Weights kQuantPair{-1, 0.3};       // b = 0.3 E3 - E2

constexpr std::array<double, 3> kD2{1, -2, 1};
constexpr std::array<double, 4> kD3{-1, 3, -3, 1};
constexpr std::array<double, 5> kD4{1, -4, 6, -4, 1};

// Cross-covariance at lag l of two filters applied to unit white noise.
template <std::size_t A, std::size_t B>
double cross(const std::array<double, A>& f, const std::array<double, B>& g, int lag) {
  double sum = 0;
  for (int i = 0; i < static_cast<int>(A); ++i) {
    const int j = i + lag;
    if (j >= 0 && j < static_cast<int>(B)) sum += f[static_cast<std::size_t>(i)] * g[static_cast<std::size_t>(j)];
  }
  return sum;
}

// terms x Var(x) for Gaussian noise of white variance a and angle-domain variance b: the
// squared differences are correlated over a few lags, Cov(d_t^2, e_(t+l)^2) = 2 c(l)^2, where
// the k-th difference of the quantization noise is the (k+1)-th difference of its angle noise.
double variance_times_terms(Weights w, double a, double b) {
  double sum = 0;
  for (int lag = -4; lag <= 4; ++lag) {
    const double c22 = a * cross(kD2, kD2, lag) + b * cross(kD3, kD3, lag);
    const double c33 = a * cross(kD3, kD3, lag) + b * cross(kD4, kD4, lag);
    const double c23 = a * cross(kD2, kD3, lag) + b * cross(kD3, kD4, lag);
    sum += 2 * (w.w2 * w.w2 * c22 * c22 + w.w3 * w.w3 * c33 * c33 + 2 * w.w2 * w.w3 * c23 * c23);
  }
  return sum;
}

struct Moments {
  double sum = 0, sum_squares = 0;
  void add(double x) {
    sum += x;
    sum_squares += x * x;
  }
  // Variance of the mean of n batch values (0 when n < 2).
  double variance_of_mean(std::uint64_t n) const {
    if (n < 2) return 0;
    const double count = static_cast<double>(n);
    const double mean = sum / count;
    return std::max(0.0, (sum_squares - count * mean * mean) / (count - 1)) / count;
  }
};

constexpr std::uint64_t kMinBatchesForSpread = 8;
constexpr double kNotWhiteSigmas = 3.29;  // b this far below 0: not white near Nyquist

// The chi-squared p-quantile: Wilson-Hilferty from 30 degrees of freedom (relative error
// below 1e-3 there, far under the interval's own uncertainty; the bisection costs ~0.1 ms,
// and the daemon asks for these once a second per axis and node, under qemu too).
double quantile(double p, double dof) {
  if (dof < 30) return allan::chi_squared_quantile(p, dof);
  const double z = p > 0.5 ? 1.959963984540054 : -1.959963984540054;  // only 0.025 and 0.975 are asked for
  const double c = 2 / (9 * dof);
  const double root = 1 - c + z * std::sqrt(c);
  return dof * root * root * root;
}

// A variance-like estimate with its variance: chi-squared interval with Satterthwaite's
// degrees of freedom 2 x^2 / Var(x).
allan::ParameterEstimate chi_squared_interval(double x, double variance) {
  allan::ParameterEstimate p;
  p.estimate = std::max(0.0, x);
  if (!(x > 0) || !(variance > 0)) {
    p.low = 0;
    p.high = p.estimate;
    return p;
  }
  const double dof = std::min(1e12, 2 * x * x / variance);
  p.low = x * dof / quantile(0.975, dof);
  p.high = x * dof / quantile(0.025, dof);
  p.identified = true;
  return p;
}

}  // namespace

void DifferenceNoise::close_batch() {
  const double n = static_cast<double>(batch_terms_);
  const double e2 = batch_d2_ / n, e3 = batch_d3_ / n;
  const double a = e3 / 20;
  const double j = kWhitePair.w2 * e2 + kWhitePair.w3 * e3;
  const double b = kQuantPair.w2 * e2 + kQuantPair.w3 * e3;
  sum_a_ += a;
  sum_aa_ += a * a;
  sum_j_ += j;
  sum_jj_ += j * j;
  sum_b_ += b;
  sum_bb_ += b * b;
  ++batches_;
  sum_d2_ += batch_d2_;
  sum_d3_ += batch_d3_;
  terms_ += batch_terms_;
  batch_d2_ = batch_d3_ = 0;
  batch_terms_ = 0;
}

double DifferenceNoise::raw_white_variance() const {
  const std::uint64_t n = terms();
  if (n == 0) return 0;
  return (sum_d3_ + batch_d3_) / (20 * static_cast<double>(n));
}

DifferenceNoiseEstimate DifferenceNoise::estimate(double tau0_s, double scale) const {
  DifferenceNoiseEstimate out;
  out.terms = terms();
  const double n = static_cast<double>(out.terms);
  out.quantization.high = out.white.high = std::numeric_limits<double>::infinity();
  if (out.terms < 8) return out;
  const double e2 = (sum_d2_ + batch_d2_) / n, e3 = (sum_d3_ + batch_d3_) / n;
  const double a_alone = e3 / 20;
  auto spread = [&](const Moments& m) { return batches_ >= kMinBatchesForSpread ? m.variance_of_mean(batches_) : 0.0; };
  const double b = kQuantPair.w2 * e2 + kQuantPair.w3 * e3;
  const double a_pair = kWhitePair.w2 * e2 + kWhitePair.w3 * e3;
  // Closed forms: under "no Q" at the white level seen, and at the pair's own (a, b).
  const double b_sd = std::sqrt(std::max(variance_times_terms(kQuantPair, a_alone, 0) / n, spread({sum_b_, sum_bb_})));
  const bool has_quantization = b - 1.96 * b_sd > 0;
  out.white_near_nyquist = b + kNotWhiteSigmas * b_sd >= 0;
  // SI: N = sqrt(a tau0) scale, Q = sqrt(b) tau0 scale.
  const double to_white = tau0_s * scale * scale, to_quantization = tau0_s * tau0_s * scale * scale;
  double a = 0, a_variance = 0;
  if (has_quantization) {
    a = a_pair;
    a_variance = std::max(variance_times_terms(kWhitePair, std::max(a_pair, 0.0), b) / n, spread({sum_j_, sum_jj_}));
    out.quantization_variance = b;
    out.quantization.identified = true;
    out.quantization.estimate = std::sqrt(b * to_quantization);
    out.quantization.low = std::sqrt(std::max(0.0, b - 1.96 * b_sd) * to_quantization);
    out.quantization.high = std::sqrt((b + 1.96 * b_sd) * to_quantization);
  } else {
    a = a_alone;
    a_variance = std::max(variance_times_terms(kWhiteAlone, a_alone, 0) / n, spread({sum_a_, sum_aa_}));
    out.quantization.estimate = 0;
    out.quantization.low = 0;
    out.quantization.high = std::sqrt(std::max(0.0, b + 1.96 * b_sd) * to_quantization);
  }
  const allan::ParameterEstimate white = chi_squared_interval(a, a_variance);
  const double net = std::max(0.0, white.estimate - rounding_variance_);
  out.white_variance = net;
  out.white.identified = white.identified && net > 0 && out.white_near_nyquist;
  out.white.estimate = std::sqrt(net * to_white);
  out.white.low = std::sqrt(std::max(0.0, white.low - rounding_variance_) * to_white);
  out.white.high = std::sqrt(std::max(0.0, white.high - rounding_variance_) * to_white);
  if (!out.white_near_nyquist) out.white.high = std::numeric_limits<double>::infinity();  // no bound from here
  if (!out.white.identified) out.white.estimate = 0;
  return out;
}

}  // namespace vimu::host::motion
