#pragma once
// The covariance of Allan-variance estimates at two averaging levels under a noise model, as
// exact sums over the second-difference kernels; the fit's generalized least squares and its
// intervals evaluate them through lag tables that keep the model-free part.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vimu/host/allan/noise_fit.hpp"
#include "vimu/host/allan/noise_terms.hpp"

namespace vimu::host::allan {
// Named, not anonymous: CovarianceCache::Tables (external linkage) holds LagTables.
namespace lag_tables {

constexpr std::size_t kLagSamples = 256;  // lags evaluated per covariance sum (exact below this)

// A piecewise-linear function on the integers: value alpha + beta u on [begin, end).
struct Piece {
  long double begin, end, alpha, beta;
};
struct Kernel {
  std::array<Piece, 3> pieces{};
  std::size_t count = 0;
};

// The second difference d = theta[k+2m] - 2 theta[k+m] + theta[k] as a kernel on:
// y (white input), the random walk's steps (a tent), and theta itself (quantization).
inline Kernel white_kernel(long double m) { return {{{{0, m, -1, 0}, {m, 2 * m, 1, 0}}}, 2}; }
inline Kernel tent_kernel(long double m) { return {{{{0, m, 0, 1}, {m, 2 * m, 2 * m, -1}}}, 2}; }
inline Kernel angle_kernel(long double m) { return {{{{0, 1, 1, 0}, {m, m + 1, -2, 0}, {2 * m, 2 * m + 1, 1, 0}}}, 3}; }

inline long double sum_of_squares_to(long double x) { return x * (x + 1) * (2 * x + 1) / 6; }  // sum_{u=1..x} u^2

// sum_u a(u) b(u - h), exactly.
inline long double cross(const Kernel& a, const Kernel& b, long double h) {
  long double total = 0;
  for (std::size_t i = 0; i < a.count; ++i) {
    for (std::size_t j = 0; j < b.count; ++j) {
      const Piece& p = a.pieces[i];
      const Piece& q = b.pieces[j];
      const long double lo = std::max(p.begin, q.begin + h);
      const long double hi = std::min(p.end, q.end + h);
      if (hi <= lo) continue;
      const long double n = hi - lo;
      const long double s1 = (lo + hi - 1) * n / 2;
      const long double s2 = sum_of_squares_to(hi - 1) - sum_of_squares_to(lo - 1);
      const long double alpha_q = q.alpha - q.beta * h;  // b(u - h) = alpha_q + beta_q u
      total += p.alpha * alpha_q * n + (p.alpha * q.beta + p.beta * alpha_q) * s1 + p.beta * q.beta * s2;
    }
  }
  return total;
}

struct LevelKernels {
  long double m;
  Kernel white, tent, angle;
};
inline LevelKernels level_kernels(std::uint64_t cluster_size) {
  const auto m = static_cast<long double>(cluster_size);
  return {m, white_kernel(m), tent_kernel(m), angle_kernel(m)};
}

// Covariance of d at two levels at lag h under the model (y units, theta in y * samples).
struct CovarianceModel {
  long double white_variance;  // N^2 / tau0: per-sample variance of white y
  long double walk_step;       // K^2 tau0: variance of one random-walk step
  long double angle_variance;  // Q^2 / tau0^2
  long double flicker;         // (2 ln 2 / pi) B^2: its AVAR level
  long double cov(const LevelKernels& a, const LevelKernels& b, long double h) const {
    return cov(a.m, b.m, cross(a.white, b.white, h), cross(a.tent, b.tent, h), cross(a.angle, b.angle, h));
  }
  // The same from the kernels' cross sums at one lag (LagTable keeps them).
  long double cov(long double ma, long double mb, long double white, long double tent_cross, long double angle) const {
    long double c = 0;
    if (white_variance > 0) c += white_variance * white;
    const long double tent = (walk_step > 0 || flicker > 0) ? tent_cross : 0;
    if (walk_step > 0) c += walk_step * tent;
    // Flicker has no finite-order kernel: use the random-walk shape scaled to its AVAR level
    // (conservative: fewer degrees of freedom than true flicker).
    if (flicker > 0) c += 3 * flicker / std::sqrt(ma * mb) * tent;
    if (angle_variance > 0) c += angle_variance * angle;
    return c;
  }
};

inline CovarianceModel covariance_model(const NoiseModel& model, double tau0) {
  const auto& v = model.value;
  return {v[kWhite] * v[kWhite] / tau0, v[kRandomWalk] * v[kRandomWalk] * tau0, v[kQuantization] * v[kQuantization] / (tau0 * tau0),
          kFlickerAvarFactor * v[kBiasInstability] * v[kBiasInstability]};
}

// sum over lags h in step Z (|h| within the kernels' support) of weight(h) * c(h)^2, by
// sampling at most kLagSamples lags (exact when the support has fewer). The table holds the
// model-free part (each lag's weight and the kernels' cross sums), so GLS iterations and other
// channels evaluate only the model's coefficients.
struct LagTable {
  struct Lag {
    long double weight, white, tent, angle;
  };
  long double ma = 0, mb = 0;  // the two levels' cluster sizes
  long double stride = 1;
  std::vector<Lag> lags;

  long double sum_squared(const CovarianceModel& model) const {
    long double total = 0;
    for (const Lag& lag : lags) {
      const long double c = model.cov(ma, mb, lag.white, lag.tent, lag.angle);
      total += lag.weight * c * c * stride;
    }
    return total;
  }
};

template <typename Weight>
LagTable lag_table(const LevelKernels& a, const LevelKernels& b, long double step, Weight weight) {
  const long double first = -std::floor((2 * b.m + 1) / step) * step;
  const long double last = std::floor((2 * a.m + 1) / step) * step;
  const long double count = (last - first) / step + 1;
  LagTable table;
  table.ma = a.m;
  table.mb = b.m;
  table.stride = count > kLagSamples ? std::ceil(count / kLagSamples) : 1;
  for (long double h = first; h <= last; h += table.stride * step) {
    table.lags.push_back({weight(h), cross(a.white, b.white, h), cross(a.tent, b.tent, h), cross(a.angle, b.angle, h)});
  }
  return table;
}

}  // namespace lag_tables

}  // namespace vimu::host::allan
