#include "vimu/host/allan/chi_squared.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vimu::host::allan {

double regularized_gamma_p(double a, double x) {
  if (x <= 0) return 0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {  // series
    double term = 1 / a;
    double sum = term;
    for (int n = 1; n < 100000 && std::fabs(term) > 1e-17 * std::fabs(sum); ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return std::min(1.0, sum * std::exp(log_prefix));
  }
  // Continued fraction for Q(a, x) (modified Lentz).
  constexpr double kTiny = 1e-300;
  double b = x + 1 - a;
  double c = 1 / kTiny;
  double d = 1 / b;
  double h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1) < 1e-16) break;
  }
  return std::max(0.0, 1 - std::exp(log_prefix) * h);
}

double chi_squared_quantile(double p, double k) {
  double low = 0;
  double high = std::max(1.0, k);
  while (regularized_gamma_p(k / 2, high / 2) < p) high *= 2;
  for (int i = 0; i < 200 && high - low > 1e-12 * high; ++i) {
    const double mid = 0.5 * (low + high);
    (regularized_gamma_p(k / 2, mid / 2) < p ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

namespace {
double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }
}  // namespace

UnifiedOrdering::UnifiedOrdering(double confidence)
    : confidence_(confidence),
      one_sided_(chi_squared_quantile(2 * confidence - 1, 1.0)),
      two_sided_(chi_squared_quantile(confidence, 1.0)) {}

double UnifiedOrdering::critical_value(double mu_over_sigma) const {
  const double two_sided = std::sqrt(two_sided_);
  const double m = mu_over_sigma;
  if (!(m > 0)) return one_sided_;  // mu = 0 (NaN too: the smaller, stated)
  if (m >= two_sided) return two_sided_;
  // The acceptance region in x is {x : t(x; mu) <= d^2}: [mu - d, mu + d] where x >= 0, and
  // where x < 0 (best mu = 0, t = mu^2 - 2 x mu) x >= mu / 2 - d^2 / (2 mu). Its probability
  // rises with d; find the d that holds the confidence.
  const auto probability = [m](double d) {
    const double lower = m >= d ? m - d : m / 2 - d * d / (2 * m);
    return normal_cdf(d) - normal_cdf(lower - m);
  };
  double low = std::sqrt(one_sided_), high = two_sided;
  for (int i = 0; i < 100 && high - low > 1e-12; ++i) {
    const double middle = 0.5 * (low + high);
    (probability(middle) < confidence_ ? low : high) = middle;
  }
  const double d = 0.5 * (low + high);
  return d * d;
}

double unified_critical_value(double mu_over_sigma, double confidence) { return UnifiedOrdering(confidence).critical_value(mu_over_sigma); }

}  // namespace vimu::host::allan
