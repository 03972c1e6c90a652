#include "vimu/host/allan/block_likelihood.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <limits>
#include <vector>

#include "vimu/host/allan/chi_squared.hpp"

namespace vimu::host::allan {
namespace {

constexpr double kUnbounded = std::numeric_limits<double>::infinity();
constexpr int kGridPoints = 97;        // log-spaced candidate K values
constexpr double kGridDecades = 6;     // from the largest plausible K down by this much
constexpr int kRefineSteps = 60;       // golden-section / bisection iterations
constexpr int kPosteriorPoints = 481;  // posterior mean grid over the same decades

NoiseModel with_random_walk(NoiseModel model, double random_walk) {
  model.value[kBiasInstability] = 0;
  model.value[kRateRamp] = 0;
  model.value[kRandomWalk] = random_walk;
  return model;
}

struct Interval {
  double low = 0, high = 0;
  bool identified = false;
};

// The interval: the unified likelihood-ratio interval (chi_squared.hpp) in mu = K^2, where the
// likelihood is near Gaussian at the small K where the choice matters. K is in it when the
// cost's rise above the minimum over K >= 0 is at most half the critical value for mu / sigma;
// so K = 0 is outside (identified) when the rise to 0 exceeds chi2(2 confidence - 1, 1) / 2.
// A fixed rise (a two-sided test, then a one-sided bound) over-covered a K below the record's
// resolution (98.75 % of 400 records, tests/unit/test_random_walk_coverage_statistics.cpp) and
// under-covers a K of a few sigma in the Gaussian limit (docs/allan.md).
// cost(K): -log L; estimate: the K of the minimum (0 if at K = 0); bottom_k, top_k: the grid's ends.
template <typename Cost>
Interval unified_interval(const Cost& cost, double estimate, double minimum, double zero_cost, double bottom_k, double top_k,
                          double confidence) {
  const UnifiedOrdering ordering(confidence);
  const double one_sided = 0.5 * ordering.critical_value(0);  // chi2(2 confidence - 1, 1) / 2
  const double rise_at_zero = zero_cost - minimum;
  const bool identified = rise_at_zero > one_sided;
  // cost(inside) <= level(inside) and cost(outside) > level(outside); in K.
  auto bisect = [&](double inside, double outside, auto level) {
    for (int i = 0; i < kRefineSteps; ++i) {
      const double middle = std::sqrt(inside * outside) > 0 ? std::sqrt(inside * outside) : 0.5 * (inside + outside);
      (cost(middle) <= level(middle) ? inside : outside) = middle;
    }
    return 0.5 * (inside + outside);
  };
  auto upper_end = [&](double inside, auto level) {  // inside: a K at or above the estimate inside the interval
    double outside = std::max(inside, bottom_k);
    while (cost(outside) <= level(outside) && outside < 1e6 * top_k) outside *= 2;
    return bisect(std::max(inside, bottom_k * 0.5), outside, level);
  };
  // sigma of mu's estimate x: from the rise to K = 0 (x^2 / (2 sigma^2)) when the minimum is
  // inside; at K = 0 (x <= 0, rise (mu^2 - 2 x mu) / (2 sigma^2)) from the rises at the one-sided
  // bound b and at b / 2. Where neither gives one, sigma is infinite: the one-sided level.
  double sigma_mu = kUnbounded, inside = estimate;
  if (estimate > 0 && rise_at_zero > 0) {
    sigma_mu = estimate * estimate / std::sqrt(2 * rise_at_zero);
  } else {
    inside = upper_end(estimate, [&](double) { return minimum + one_sided; });
    const double curvature_part = 2 * one_sided - 4 * (cost(inside / std::numbers::sqrt2) - minimum);
    if (curvature_part > 0) sigma_mu = inside * inside / std::sqrt(2 * curvature_part);
  }
  const auto level = [&](double k) { return minimum + 0.5 * ordering.critical_value(k * k / sigma_mu); };
  const double high = upper_end(inside, level);
  double low = 0;
  if (identified) {
    double below = estimate;
    while (below > bottom_k && cost(below) <= level(below)) below *= 0.5;
    if (cost(below) > level(below)) {
      low = bisect(estimate, below, level);
    } else {
      // Above the level only between 0 and the smallest candidate: bisect linearly.
      double in = below, out = 0;
      for (int i = 0; i < kRefineSteps; ++i) {
        const double middle = 0.5 * (in + out);
        (cost(middle) <= level(middle) ? in : out) = middle;
      }
      low = 0.5 * (in + out);
    }
  }
  return {low, high, identified};
}

}  // namespace

BlockSeries block_series(const BlockMeans& blocks, double scale) {
  BlockSeries series;
  series.block_length = blocks.block_length();
  series.means.resize(blocks.blocks());
  const double to_mean = scale / static_cast<double>(blocks.block_length());
  for (std::size_t i = 0; i < blocks.blocks(); ++i) series.means[i] = static_cast<double>(blocks.block_sum(i)) * to_mean;
  return series;
}

DifferenceCovariance difference_covariance(const NoiseModel& model, double tau0_s, std::uint64_t block_length) {
  const double length = static_cast<double>(block_length);
  const double white = model.value[kWhite] * model.value[kWhite] / tau0_s;           // per-sample variance
  const double step = model.value[kRandomWalk] * model.value[kRandomWalk] * tau0_s;  // per-sample walk step
  const double block_s = length * tau0_s;
  const double angle = model.value[kQuantization] * model.value[kQuantization] / (block_s * block_s);
  // A walk step at position p of block j weighs p / L in d_j and (L - p) / L in d_{j-1}:
  // sums over p = 0 .. L-1 of the squares and of the products, in closed form.
  const double walk0 = (2 * length * length + 1) / (3 * length);
  const double walk1 = (length * length - 1) / (6 * length);
  DifferenceCovariance c;
  c.lag0 = 2 * white / length + step * walk0 + 6 * angle;
  c.lag1 = -white / length + step * walk1 - 4 * angle;
  c.lag2 = angle;
  return c;
}

namespace {

// One model's pass over a segment's block-mean differences: the banded Cholesky factor L of
// the Toeplitz covariance row by row, z = L^-1 d. Its rows depend only on the two before; once
// a row repeats the one before exactly (within tens of rows), every later row is that row, so
// it and its log are reused (the same values, so the same sum).
struct LikelihoodChain {
  double total = 0;
  bool failed = false;  // the covariance is not positive definite: infinite cost
  DifferenceCovariance g{};
  double diagonal_2 = 1, diagonal_1 = 1, sub_1 = 0, z_2 = 0, z_1 = 0, log_c = 0;
  bool steady = false;

  void start_segment(const DifferenceCovariance& covariance) {
    g = covariance;
    diagonal_2 = 1, diagonal_1 = 1, sub_1 = 0, z_2 = 0, z_1 = 0, log_c = 0;
    steady = false;
  }
  void row(std::size_t i, double d) {
    if (steady) {  // a, b, c of the steady row are kept in sub_1, diagonal_2, diagonal_1
      const double z = (d - sub_1 * z_2 - diagonal_2 * z_1) / diagonal_1;
      total += log_c + 0.5 * z * z;
      z_2 = z_1;
      z_1 = z;
      return;
    }
    if (failed) return;
    const double a = i >= 2 ? g.lag2 / diagonal_2 : 0;
    const double b = i >= 1 ? (g.lag1 - a * sub_1) / diagonal_1 : 0;
    const double square = g.lag0 - a * a - b * b;
    if (!(square > 0)) {
      failed = true;
      return;
    }
    const double c = std::sqrt(square);
    const double z = (d - a * z_2 - b * z_1) / c;
    log_c = std::log(c);
    total += log_c + 0.5 * z * z;
    steady = i >= 3 && c == diagonal_1 && diagonal_1 == diagonal_2 && b == sub_1;
    diagonal_2 = diagonal_1;
    diagonal_1 = c;
    sub_1 = b;
    z_2 = z_1;
    z_1 = z;
    if (steady) {
      sub_1 = a;
      diagonal_2 = b;
    }
  }
};

constexpr std::size_t kChainsAtOnce = 4;  // independent chains interleaved: the CPU overlaps their latencies

// The costs of `count` models (at most kChainsAtOnce), each exactly as alone.
void chains_of_likelihood(const std::vector<BlockSeries>& segments, const NoiseModel* models, std::size_t count, double tau0_s,
                          double* costs) {
  std::array<LikelihoodChain, kChainsAtOnce> chains{};
  for (const BlockSeries& segment : segments) {
    if (segment.means.size() < 2) continue;
    for (std::size_t c = 0; c < count; ++c) {
      chains[c].start_segment(difference_covariance(models[c], tau0_s, segment.block_length));
    }
    for (std::size_t i = 0; i + 1 < segment.means.size(); ++i) {
      const double d = segment.means[i + 1] - segment.means[i];
      for (std::size_t c = 0; c < count; ++c) chains[c].row(i, d);
    }
  }
  for (std::size_t c = 0; c < count; ++c) costs[c] = chains[c].failed ? kUnbounded : chains[c].total;
}

// Costs of K = exp(log_k[i]) for every i.
std::vector<double> costs_at(const std::vector<BlockSeries>& segments, const NoiseModel& model, double tau0_s,
                             const std::vector<double>& log_k) {
  std::vector<NoiseModel> models;
  for (double x : log_k) models.push_back(with_random_walk(model, std::exp(x)));
  return negative_log_likelihoods(segments, models, tau0_s);
}

}  // namespace

double negative_log_likelihood(const std::vector<BlockSeries>& segments, const NoiseModel& model, double tau0_s) {
  double cost = 0;
  chains_of_likelihood(segments, &model, 1, tau0_s, &cost);
  return cost;
}

std::vector<double> negative_log_likelihoods(const std::vector<BlockSeries>& segments, const std::vector<NoiseModel>& models,
                                             double tau0_s) {
  std::vector<double> costs(models.size());
  for (std::size_t first = 0; first < models.size(); first += kChainsAtOnce) {
    chains_of_likelihood(segments, models.data() + first, std::min(kChainsAtOnce, models.size() - first), tau0_s, costs.data() + first);
  }
  return costs;
}

namespace {

// The posterior mean of K under the Jeffreys prior. The MLE is biased low when only a few
// octaves carry K (its likelihood is skewed towards large K); the Fisher information of K^2
// grows as K^-3 here (white noise dominating the fast part), so the Jeffreys prior is
// p(K) ~ K^-1/2. Integrated on a fine grid in log K below `top`, plus the stretch below the
// grid where the likelihood equals its value at K = 0 (`zero_cost`). `minimum`: the smallest
// cost seen, which scales the likelihoods; `fallback` when no weight is left.
double jeffreys_posterior_mean(const std::vector<BlockSeries>& segments, const NoiseModel& model, double tau0_s, double top, double minimum,
                               double zero_cost, double fallback) {
  const double bottom = top - kGridDecades * std::log(10.0);
  double weight = 0, weighted_k = 0;
  std::vector<double> posterior(kPosteriorPoints);
  for (int i = 0; i < kPosteriorPoints; ++i) posterior[static_cast<std::size_t>(i)] = bottom + (top - bottom) * i / (kPosteriorPoints - 1);
  const std::vector<double> posterior_costs = costs_at(segments, model, tau0_s, posterior);
  for (int i = 0; i < kPosteriorPoints; ++i) {
    const double log_k = posterior[static_cast<std::size_t>(i)];
    const double k = std::exp(log_k);
    const double w = std::exp(minimum - posterior_costs[static_cast<std::size_t>(i)]) * std::sqrt(k);  // density in log K: L(K) K^-1/2 K
    weight += w;
    weighted_k += w * k;
  }
  const double spacing = (top - bottom) / (kPosteriorPoints - 1);
  const double k_bottom = std::exp(bottom), zero_likelihood = std::exp(minimum - zero_cost);
  weight = weight * spacing + 2 * zero_likelihood * std::sqrt(k_bottom);
  weighted_k = weighted_k * spacing + (2.0 / 3.0) * zero_likelihood * k_bottom * std::sqrt(k_bottom);
  return weight > 0 ? weighted_k / weight : fallback;
}

}  // namespace

LikelihoodEstimate random_walk_by_likelihood(const std::vector<BlockSeries>& segments, const NoiseModel& model, double tau0_s,
                                             double confidence) {
  LikelihoodEstimate result;
  double mean_square = 0;
  double walk_per_k2 = 0;  // lag-0 variance one unit of K^2 adds, largest over the segments
  for (const BlockSeries& segment : segments) {
    for (std::size_t i = 0; i + 1 < segment.means.size(); ++i) {
      const double d = segment.means[i + 1] - segment.means[i];
      mean_square += d * d;
      ++result.differences;
    }
    NoiseModel unit;
    unit.value[kRandomWalk] = 1;
    walk_per_k2 = std::max(walk_per_k2, difference_covariance(unit, tau0_s, segment.block_length).lag0);
  }
  if (result.differences < kMinimumDifferences || !(mean_square > 0) || !(walk_per_k2 > 0)) return result;
  mean_square /= static_cast<double>(result.differences);

  auto cost = [&](double random_walk) { return negative_log_likelihood(segments, with_random_walk(model, random_walk), tau0_s); };
  // Candidates: from a K whose walk alone explains 100 times the observed variance, down.
  const double top = std::log(std::sqrt(100 * mean_square / walk_per_k2));
  const double step = kGridDecades * std::log(10.0) / (kGridPoints - 1);
  auto at = [&](double log_k) { return cost(std::exp(log_k)); };
  int best = 0;
  double best_cost = kUnbounded;
  std::vector<double> grid(kGridPoints);
  for (int i = 0; i < kGridPoints; ++i) grid[static_cast<std::size_t>(i)] = top - step * i;
  const std::vector<double> grid_costs = costs_at(segments, model, tau0_s, grid);
  for (int i = 0; i < kGridPoints; ++i) {
    const double c = grid_costs[static_cast<std::size_t>(i)];
    if (c < best_cost) {
      best_cost = c;
      best = i;
    }
  }
  const double zero_cost = cost(0);
  if (!std::isfinite(best_cost) && !std::isfinite(zero_cost)) return result;

  // Golden-section refinement of the minimum in log K between the neighbouring candidates.
  double estimate = 0, minimum = zero_cost;
  if (best_cost < zero_cost) {
    double lo = top - step * std::min(best + 1, kGridPoints - 1), hi = top - step * std::max(best - 1, 0);
    const double ratio = 0.5 * (std::sqrt(5.0) - 1);
    double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
    double f1 = at(x1), f2 = at(x2);
    for (int i = 0; i < kRefineSteps; ++i) {
      if (f1 < f2) {
        hi = x2, x2 = x1, f2 = f1, x1 = hi - ratio * (hi - lo), f1 = at(x1);
      } else {
        lo = x1, x1 = x2, f1 = f2, x2 = lo + ratio * (hi - lo), f2 = at(x2);
      }
    }
    const double x = f1 < f2 ? x1 : x2;
    estimate = std::exp(x);
    minimum = std::min({f1, f2, best_cost});
    if (minimum == best_cost && best_cost < std::min(f1, f2)) estimate = std::exp(top - step * best);
  }

  const Interval interval =
      unified_interval(cost, estimate, minimum, zero_cost, std::exp(top - step * (kGridPoints - 1)), std::exp(top), confidence);
  result.applied = true;
  result.maximum_likelihood = estimate;
  result.random_walk.estimate = jeffreys_posterior_mean(segments, model, tau0_s, top, minimum, zero_cost, estimate);
  result.random_walk.low = interval.low;
  result.random_walk.high = interval.high;
  result.random_walk.identified = interval.identified;
  return result;
}

double random_walk_cramer_rao_relative(double white_noise, double random_walk, double tau0_s, std::uint64_t samples, bool white_known) {
  if (samples < 3 || !(random_walk > 0)) return kUnbounded;
  const double white = white_noise * white_noise / tau0_s;
  const double step = random_walk * random_walk * tau0_s;
  const std::uint64_t m = samples - 1;  // differences: covariance 2 white + step, -white
  long double walk_walk = 0, walk_white = 0, white_white = 0;
  for (std::uint64_t k = 1; k <= m; ++k) {
    const double c = std::cos(std::numbers::pi * static_cast<double>(k) / static_cast<double>(m + 1));
    const long double eigenvalue = 2 * white + step - 2 * white * c;
    const long double d_walk = 1, d_white = 2 - 2 * c;
    walk_walk += d_walk * d_walk / (eigenvalue * eigenvalue);
    walk_white += d_walk * d_white / (eigenvalue * eigenvalue);
    white_white += d_white * d_white / (eigenvalue * eigenvalue);
  }
  // Fisher information (1/2) tr(S^-1 dS S^-1 dS) in the shared eigenbasis.
  walk_walk *= 0.5L, walk_white *= 0.5L, white_white *= 0.5L;
  const long double variance_step = white_known ? 1 / walk_walk : white_white / (walk_walk * white_white - walk_white * walk_white);
  // K = sqrt(step / tau0): relative sd of K is half that of the step variance.
  return 0.5 * std::sqrt(static_cast<double>(variance_step)) / step;
}

}  // namespace vimu::host::allan
