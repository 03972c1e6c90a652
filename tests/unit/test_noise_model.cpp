// The extended noise model (host/allan/noise_terms, model_fit): every term's Allan variance
// against a brute-force sum over its autocovariance (or its steps), the Gauss-Markov term
// against a simulated AR(1) and the continuous formula of allan-facts, and the fit recovering
// a known model (structure and values) from its exact curve.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "vimu/host/allan/model_fit.hpp"
#include "vimu/host/allan/noise_terms.hpp"

namespace vimu::host::allan {
namespace {

constexpr double kTau0 = 0.01;

// AVAR(m) from an autocovariance r(h) by the definition: Var(S2 - S1) / (2 m^2), S1 and S2
// adjacent sums of m samples (brute force over every pair of samples).
template <typename R>
double avar_from_autocovariance(R r, std::uint64_t m) {
  double total = 0;
  const auto n = static_cast<long long>(m);
  for (long long i = 0; i < 2 * n; ++i) {
    for (long long j = 0; j < 2 * n; ++j) {
      const double wi = i < n ? -1 : 1, wj = j < n ? -1 : 1;
      total += wi * wj * r(std::llabs(i - j));
    }
  }
  return total / (2.0 * static_cast<double>(m * m));
}

TEST(NoiseTerms, StationaryTermsMatchTheirAutocovariance) {
  for (std::uint64_t m : {1U, 2U, 3U, 10U, 57U, 200U}) {
    for (double time : {0.03, 1.0, 300.0}) {
      const double phi = std::exp(-kTau0 / time);
      const double expected = avar_from_autocovariance([&](long long h) { return 4.0 * std::pow(phi, static_cast<double>(h)); }, m);
      EXPECT_NEAR(term_avar({TermKind::GaussMarkov, {2.0, time}}, m, kTau0) / expected, 1, 1e-9) << m << " " << time;
    }
    for (double f : {0.3, 7.0, 43.0}) {
      const double w = 2 * M_PI * f * kTau0;
      const double expected = avar_from_autocovariance([&](long long h) { return 0.5 * 9 * std::cos(w * static_cast<double>(h)); }, m);
      EXPECT_NEAR(term_avar({TermKind::Sinusoid, {3.0, f}}, m, kTau0), expected, 1e-9 * 9) << m << " " << f;
    }
    // Oscillations: bands at 0.05 Hz (the long double branch), 7, 19.9 and 43 Hz, narrow and wide.
    for (double f : {0.05, 7.0, 19.9, 43.0}) {
      for (double time : {0.05, 0.2, 30.0}) {
        const double phi = std::exp(-kTau0 / time), w = 2 * M_PI * f * kTau0;
        const double expected = avar_from_autocovariance(
            [&](long long h) { return 4.0 * std::pow(phi, static_cast<double>(h)) * std::cos(w * static_cast<double>(h)); }, m);
        EXPECT_NEAR(term_avar({TermKind::Oscillation, {2.0, f, time}}, m, kTau0), expected, 1e-9 * std::fabs(expected) + 1e-12)
            << m << " " << f << " " << time;
      }
    }
    for (unsigned length : {1U, 2U, 3U, 4U}) {
      const double variance = 0.5 * 0.5 / kTau0;  // N = 0.5
      const double expected = avar_from_autocovariance(
          [&](long long h) { return h < length ? variance * (length - static_cast<double>(h)) / (length * length) : 0.0; }, m);
      EXPECT_NEAR(term_avar({TermKind::White, {0.5, 0}}, m, kTau0, length) / expected, 1, 1e-12) << m << " " << length;
    }
    const double rounding = term_avar({TermKind::Rounding, {0.06, 0}}, m, kTau0);
    EXPECT_NEAR(rounding, avar_from_autocovariance([](long long h) { return h == 0 ? 0.06 * 0.06 / 12 : 0.0; }, m), 1e-15);
  }
}

TEST(NoiseTerms, RandomWalkAndQuantizationMatchTheirSteps) {
  for (std::uint64_t m : {1U, 2U, 5U, 64U}) {
    // y_i = sum_{j <= i} s_j, var(s) = K^2 tau0: the second difference of the sums weighs step j
    // by C_j = sum_{i >= j} w_i.
    const double k = 0.3;
    double weights = 0;
    for (long long j = 0; j < 2 * static_cast<long long>(m); ++j) {
      double c = 0;
      for (long long i = j; i < 2 * static_cast<long long>(m); ++i) c += i < static_cast<long long>(m) ? -1 : 1;
      weights += c * c;
    }
    EXPECT_NEAR(term_avar({TermKind::RandomWalk, {k, 0}}, m, kTau0), k * k * kTau0 * weights / (2.0 * static_cast<double>(m * m)), 1e-15);
    // Angle quantization: the angle's error e (variance Q^2 here) enters as e2 - 2 e1 + e0.
    const double q = 0.02;
    EXPECT_NEAR(term_avar({TermKind::Quantization, {q, 0}}, m, kTau0), 6 * q * q / (2 * static_cast<double>(m * m) * kTau0 * kTau0), 1e-9);
  }
}

// A simulated AR(1) (sigma 1e-3, T 5 s, dt 0.01 s: the case of allan-facts) by the overlapping
// estimator, and the continuous formula, which the sampled process exceeds 1.5x at m = 1.
TEST(NoiseTerms, GaussMarkovAgainstASimulationAndTheContinuousFormula) {
  const double sigma = 1e-3, time = 5.0;
  const double phi = std::exp(-kTau0 / time);
  std::mt19937_64 random(11);
  std::normal_distribution<double> unit;
  const std::size_t n = 2'000'000;
  std::vector<double> theta(n + 1, 0.0);
  double x = sigma * unit(random);
  for (std::size_t i = 0; i < n; ++i) {
    x = phi * x + sigma * std::sqrt(1 - phi * phi) * unit(random);
    theta[i + 1] = theta[i] + x;
  }
  auto continuous = [&](double tau) {
    const double q2 = 2 * sigma * sigma / time;
    return q2 * time * time / tau * (1 - time / (2 * tau) * (3 - 4 * std::exp(-tau / time) + std::exp(-2 * tau / time)));
  };
  for (std::uint64_t m : {1U, 10U, 100U, 500U}) {
    double sum = 0;
    for (std::size_t k = 0; k + 2 * m <= n; ++k) {
      const double d = theta[k + 2 * m] - 2 * theta[k + m] + theta[k];
      sum += d * d;
    }
    const double simulated = sum / (2.0 * static_cast<double>(m * m) * static_cast<double>(n - 2 * m + 1));
    const double exact = term_avar({TermKind::GaussMarkov, {sigma, time}}, m, kTau0);
    EXPECT_NEAR(simulated / exact, 1, 0.05) << m;
    if (m >= 100) {
      EXPECT_NEAR(continuous(static_cast<double>(m) * kTau0) / exact, 1, 0.01) << m;
    }
  }
  EXPECT_NEAR(term_avar({TermKind::GaussMarkov, {sigma, time}}, 1, kTau0) / continuous(kTau0), 1.5, 0.01);
}

std::vector<TauEstimate> exact_taus(const Model& model, double edf) {
  std::vector<TauEstimate> taus;
  for (double m = 1; m < 2e5; m *= std::pow(2.0, 1.0 / 8)) {
    TauEstimate t;
    t.cluster_size = static_cast<std::uint64_t>(std::llround(m));
    if (!taus.empty() && taus.back().cluster_size == t.cluster_size) continue;
    t.tau_s = static_cast<double>(t.cluster_size) * kTau0;
    t.avar = model.avar(t.cluster_size, kTau0);
    t.edf = std::max(2.0, edf / static_cast<double>(t.cluster_size));
    t.avar_low = t.avar * (1 - 2 * std::sqrt(2 / t.edf));
    t.avar_high = t.avar * (1 + 2 * std::sqrt(2 / t.edf));
    taus.push_back(t);
  }
  return taus;
}

TEST(ModelFit, RecoversAKnownModelFromItsCurve) {
  Model truth;
  truth.filter_samples = 2;
  truth.terms = {{TermKind::White, {7e-4, 0}},
                 {TermKind::RandomWalk, {8e-6, 0}},
                 {TermKind::GaussMarkov, {2.5e-4, 120}},
                 {TermKind::Sinusoid, {6e-3, 0.56}}};
  const ModelFit fit = fit_model(exact_taus(truth, 1e6), kTau0);
  ASSERT_TRUE(fit.valid);
  EXPECT_TRUE(fit.goodness.fits);
  EXPECT_EQ(fit.model.filter_samples, 2U);
  EXPECT_LT(fit.goodness.ratio_max, 1.01);
  EXPECT_GT(fit.goodness.ratio_min, 0.99);
  auto find = [&](TermKind kind) -> const TermEstimate* {
    for (const auto& e : fit.terms) {
      if (e.term.kind == kind) return &e;
    }
    return nullptr;
  };
  ASSERT_NE(find(TermKind::GaussMarkov), nullptr) << fit.structure;
  ASSERT_NE(find(TermKind::Sinusoid), nullptr) << fit.structure;
  EXPECT_NEAR(find(TermKind::White)->term.value[0] / 7e-4, 1, 0.01);
  EXPECT_NEAR(find(TermKind::GaussMarkov)->term.value[1] / 120, 1, 0.05);
  EXPECT_NEAR(find(TermKind::Sinusoid)->term.value[1] / 0.56, 1, 0.01);
  EXPECT_NEAR(find(TermKind::Sinusoid)->term.value[0] / 6e-3, 1, 0.02);
}

TEST(ModelFit, GoodnessSaysWhenACurveDoesNotFit) {
  Model truth;
  truth.terms = {{TermKind::White, {1e-3, 0}}, {TermKind::GaussMarkov, {3e-4, 30}}};
  const std::vector<TauEstimate> taus = exact_taus(truth, 1e7);
  Model white_only;
  white_only.terms = {{TermKind::White, {1e-3, 0}}};
  std::vector<double> curve;
  for (const auto& t : taus) curve.push_back(white_only.avar(t.cluster_size, kTau0));
  const GoodnessOfFit g = goodness_of_fit(taus, curve);
  EXPECT_FALSE(g.fits);
  EXPECT_LT(g.ratio_min, 0.77);
  std::vector<double> right;
  for (const auto& t : taus) right.push_back(truth.avar(t.cluster_size, kTau0));
  EXPECT_TRUE(goodness_of_fit(taus, right).fits);
}

// A right model whose measured curve strays as a short record's does: fit / measured 1.39
// over an octave (the measurement 0.72 times the truth) is chance at edf 11 (its 99.9 %
// interval: measured / true in [0.38, 1.74], scipy.stats.chi2) and a misfit at edf 200.
TEST(ModelFit, GoodnessWeighsAStrayByTheEstimatesOwnEdf) {
  Model white;
  white.terms = {{TermKind::White, {1e-3, 0}}};
  auto strayed = [&](double edf_at_stray) {
    std::vector<TauEstimate> taus = exact_taus(white, 1e7);
    std::vector<double> curve;
    for (std::size_t i = 0; i < taus.size(); ++i) {
      curve.push_back(taus[i].avar);
      if (i >= 80 && i < 88) {
        taus[i].edf = edf_at_stray;
        taus[i].avar *= 0.72 * 0.72;
        taus[i].avar_low = taus[i].avar * 0.5;
        taus[i].avar_high = taus[i].avar * 1.4;
      }
    }
    return goodness_of_fit(taus, curve);
  };
  const GoodnessOfFit chance = strayed(11);
  EXPECT_EQ(chance.ratio_outside, 0U);
  EXPECT_NEAR(chance.ratio_max, 1 / 0.72, 1e-9);
  EXPECT_TRUE(chance.fits);
  const GoodnessOfFit misfit = strayed(200);
  EXPECT_EQ(misfit.ratio_outside, 8U);
  EXPECT_FALSE(misfit.fits);
}

// The share of taus inside the measured intervals: 80 % fits, less does not.
TEST(ModelFit, GoodnessNeedsFourFifthsOfTheTausInsideTheirIntervals) {
  Model white;
  white.terms = {{TermKind::White, {1e-3, 0}}};
  auto outside = [&](std::size_t count) {
    std::vector<TauEstimate> taus = exact_taus(white, 1e9);
    std::vector<double> curve;
    for (std::size_t i = 0; i < taus.size(); ++i) curve.push_back(taus[i].avar * (i < count ? 1.2 : 1.0));
    return goodness_of_fit(taus, curve);
  };
  const std::size_t taus = outside(0).taus;
  ASSERT_GT(taus, 100U);
  EXPECT_TRUE(outside(taus / 5).fits) << outside(taus / 5).within << " of " << taus;
  EXPECT_FALSE(outside(taus / 5 + 2).fits);
}

}  // namespace
}  // namespace vimu::host::allan
