// Chi-squared quantiles against tables, EDF against NIST SP 1065's closed forms, and the
// noise fit on exact model curves.
#include <gtest/gtest.h>

#include <cmath>

#include "vimu/host/allan/chi_squared.hpp"
#include "vimu/host/allan/noise_fit.hpp"

namespace vimu::host::allan {
namespace {

TEST(ChiSquared, QuantilesMatchTables) {
  EXPECT_NEAR(chi_squared_quantile(0.975, 1), 5.0239, 1e-3);
  EXPECT_NEAR(chi_squared_quantile(0.025, 1), 0.000982, 2e-6);
  EXPECT_NEAR(chi_squared_quantile(0.025, 10), 3.2470, 1e-3);
  EXPECT_NEAR(chi_squared_quantile(0.975, 10), 20.4832, 1e-3);
  EXPECT_NEAR(chi_squared_quantile(0.5, 2), 2 * std::log(2.0), 1e-9);  // exponential median
  EXPECT_NEAR(chi_squared_quantile(0.975, 1000), 1089.53, 0.05);
  EXPECT_NEAR(regularized_gamma_p(1, 1), 1 - std::exp(-1.0), 1e-12);
}

std::vector<LevelEstimate> model_levels(const NoiseModel& model, double tau0, std::uint64_t samples, bool dyadic_only) {
  std::vector<LevelEstimate> levels;
  for (std::uint64_t m = 1; 2 * m < samples; m = dyadic_only ? 2 * m : m + std::max<std::uint64_t>(1, m / 8)) {
    LevelEstimate e;
    e.cluster_size = m;
    e.terms_overlapping = samples - 2 * m + 1;
    e.avar_overlapping = model.avar(static_cast<double>(m) * tau0);
    levels.push_back(e);
  }
  return levels;
}

TEST(Edf, MatchesNistFormsForWhiteAndRandomWalk) {
  const double n = 1440000;
  NoiseModel white, walk;
  white.value[kWhite] = 0.01;
  walk.value[kRandomWalk] = 1e-4;
  const auto levels = model_levels(white, 0.005, 1440000, true);
  const auto w = tau_estimates(levels, 0.005, 1, white);
  const auto r = tau_estimates(levels, 0.005, 1, walk);
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double m = static_cast<double>(w[i].cluster_size);
    if (m > n / 8) continue;
    const double nist_white = (3 * (n - 1) / (2 * m) - 2 * (n - 2) / n) * 4 * m * m / (4 * m * m + 5);
    const double nist_walk = ((n - 2) / m) * ((n - 1) * (n - 1) - 3 * m * (n - 1) + 4 * m * m) / ((n - 3) * (n - 3));
    EXPECT_NEAR(w[i].edf / nist_white, 1, 0.02) << m;
    if (m >= 4) {
      EXPECT_NEAR(r[i].edf / nist_walk, 1, 0.10) << m;  // NIST's RW FM form is itself approximate
    }
    EXPECT_LT(w[i].avar_low, w[i].avar);
    EXPECT_GT(w[i].avar_high, w[i].avar);
  }
}

TEST(NoiseFit, RecoversAnExactModelCurve) {
  NoiseModel truth;
  truth.value[kWhite] = 0.015;
  truth.value[kRandomWalk] = 5e-5;
  truth.value[kBiasInstability] = 2e-4;
  const auto levels = model_levels(truth, 0.005, 1440000, false);
  const FitResult fit = fit_noise_model(levels, 0.005, 1.0);
  EXPECT_NEAR(fit.parameters[kWhite].estimate / 0.015, 1, 1e-6);
  EXPECT_NEAR(fit.parameters[kRandomWalk].estimate / 5e-5, 1, 1e-4);
  EXPECT_NEAR(fit.parameters[kBiasInstability].estimate / 2e-4, 1, 1e-4);
  EXPECT_TRUE(fit.parameters[kWhite].identified);
  EXPECT_LT(fit.parameters[kQuantization].estimate, 1e-9);
  EXPECT_FALSE(fit.parameters[kRateRamp].identified);
  EXPECT_LE(fit.parameters[kWhite].low, 0.015);
  EXPECT_GE(fit.parameters[kWhite].high, 0.015);
  EXPECT_EQ(fit.taus.size(), levels.size());
}

TEST(LineMethod, ReadsTheSlopesOfAnExactCurve) {
  NoiseModel truth;
  truth.value[kWhite] = 0.015;
  truth.value[kRandomWalk] = 5e-4;
  const auto taus = tau_estimates(model_levels(truth, 0.005, 1 << 24, false), 0.005, 1.0, truth);
  const auto line = fixed_slope_line_method(taus);
  EXPECT_NEAR(line.white_noise / 0.015, 1, 0.02);
  EXPECT_NEAR(line.random_walk / 5e-4, 1, 0.05);
  EXPECT_LT(line.white_tau_s, line.walk_tau_s);
}

}  // namespace
}  // namespace vimu::host::allan
