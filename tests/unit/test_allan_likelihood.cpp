// The block-mean likelihood of K: the bounded block store against plain sums, the
// difference covariance against explicit weights, the banded likelihood against a dense
// Cholesky, the closed-form Cramer-Rao bound against a dense Fisher information, and the
// refinement's interval coverage on simulated white noise + random walk, and the unified
// interval's critical value against a brute-force construction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/block_means.hpp"
#include "vimu/host/allan/chi_squared.hpp"

namespace vimu::host::allan {
namespace {

TEST(BlockMeans, KeepsExactSumsOfPowerOfTwoBlocksWithinCapacity) {
  std::mt19937_64 random(7);
  std::uniform_int_distribution<std::int64_t> value(-1000000, 1000000);
  std::vector<std::int64_t> series(5 * kBlockCapacity + 123);
  for (auto& v : series) v = value(random);
  for (std::size_t n :
       {std::size_t{0}, std::size_t{1}, kBlockCapacity - 1, kBlockCapacity, kBlockCapacity + 1, 2 * kBlockCapacity + 1, series.size()}) {
    BlockMeans blocks;
    blocks.push(series.data(), n);
    // The block length is the smallest power of two that fits the series in the capacity.
    std::uint64_t length = 1;
    while (n / length > kBlockCapacity) length *= 2;
    ASSERT_EQ(blocks.block_length(), length) << n;
    ASSERT_EQ(blocks.blocks(), n / length) << n;
    for (std::size_t j = 0; j < blocks.blocks(); ++j) {
      std::int64_t sum = 0;
      for (std::size_t i = j * length; i < (j + 1) * length; ++i) sum += series[i];
      ASSERT_EQ(blocks.block_sum(j), sum) << n << " block " << j;
    }
  }
}

// Covariance of d_j and d_{j+h} from explicit weights of every white sample, walk step and
// edge angle error on the differences of block means (index by sample).
double brute_covariance(const NoiseModel& model, double tau0, std::size_t length, std::size_t lag) {
  const std::size_t blocks = lag + 3, n = blocks * length;
  auto difference_weights = [&](std::size_t j, std::vector<double>& white, std::vector<double>& walk, std::vector<double>& angle) {
    white.assign(n, 0), walk.assign(n, 0), angle.assign(n + 1, 0);
    const double inverse = 1.0 / static_cast<double>(length);
    for (std::size_t b : {j, j + 1}) {
      const double sign = b == j + 1 ? 1 : -1;
      for (std::size_t i = b * length; i < (b + 1) * length; ++i) {
        white[i] += sign * inverse;
        for (std::size_t k = 0; k <= i; ++k) walk[k] += sign * inverse;  // y_i = sum_{k<=i} u_k
      }
      const double block_s = static_cast<double>(length) * tau0;
      angle[(b + 1) * length] += sign / block_s;
      angle[b * length] -= sign / block_s;
    }
  };
  std::vector<double> w1, u1, a1, w2, u2, a2;
  difference_weights(0, w1, u1, a1);
  difference_weights(lag, w2, u2, a2);
  double white = 0, walk = 0, angle = 0;
  for (std::size_t i = 0; i < n; ++i) white += w1[i] * w2[i], walk += u1[i] * u2[i];
  for (std::size_t i = 0; i <= n; ++i) angle += a1[i] * a2[i];
  const auto& v = model.value;
  return white * v[kWhite] * v[kWhite] / tau0 + walk * v[kRandomWalk] * v[kRandomWalk] * tau0 + angle * v[kQuantization] * v[kQuantization];
}

NoiseModel model_qnk(double q, double n, double k) {
  NoiseModel model;
  model.value[kQuantization] = q;
  model.value[kWhite] = n;
  model.value[kRandomWalk] = k;
  return model;
}

TEST(BlockLikelihood, DifferenceCovarianceMatchesExplicitWeights) {
  const double tau0 = 0.005;
  for (const NoiseModel& model : {model_qnk(0, 0.015, 5e-5), model_qnk(0, 0, 1e-3), model_qnk(1e-3, 0, 0), model_qnk(2e-4, 0.02, 3e-4)}) {
    for (std::size_t length : {1UL, 2UL, 3UL, 8UL, 13UL}) {
      const DifferenceCovariance c = difference_covariance(model, tau0, length);
      const double lags[3] = {c.lag0, c.lag1, c.lag2};
      for (std::size_t lag = 0; lag < 4; ++lag) {
        const double expected = brute_covariance(model, tau0, length, lag);
        const double got = lag < 3 ? lags[lag] : 0;
        EXPECT_NEAR(got, expected, 1e-12 * std::fabs(brute_covariance(model, tau0, length, 0))) << length << " lag " << lag;
      }
    }
  }
}

// The cost by a dense Cholesky factorization of each segment's covariance (the reference).
double dense_cost(const std::vector<BlockSeries>& segments, const NoiseModel& model, double tau0) {
  double dense = 0;
  for (const BlockSeries& s : segments) {
    const auto n = static_cast<Eigen::Index>(s.means.size() - 1);
    const DifferenceCovariance c = difference_covariance(model, tau0, s.block_length);
    Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd d(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      d(i) = s.means[static_cast<std::size_t>(i) + 1] - s.means[static_cast<std::size_t>(i)];
      sigma(i, i) = c.lag0;
      if (i + 1 < n) sigma(i, i + 1) = sigma(i + 1, i) = c.lag1;
      if (i + 2 < n) sigma(i, i + 2) = sigma(i + 2, i) = c.lag2;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(sigma);
    EXPECT_EQ(llt.info(), Eigen::Success);
    const Eigen::MatrixXd l = llt.matrixL();
    dense += l.diagonal().array().log().sum() + 0.5 * d.dot(llt.solve(d));
  }
  return dense;
}

TEST(BlockLikelihood, BandedLikelihoodEqualsDenseCholesky) {
  std::mt19937_64 random(3);
  std::normal_distribution<double> normal;
  const double tau0 = 0.01;
  const NoiseModel model = model_qnk(3e-4, 0.02, 2e-3);
  std::vector<BlockSeries> segments(2);
  segments[0].block_length = 4, segments[1].block_length = 16;
  segments[0].means.resize(40), segments[1].means.resize(25);
  for (BlockSeries& s : segments) {
    for (double& m : s.means) m = 0.05 * normal(random);
  }
  const double dense = dense_cost(segments, model, tau0);
  EXPECT_NEAR(negative_log_likelihood(segments, model, tau0), dense, 1e-9 * std::fabs(dense));
}

// Several models through the data at once (the grid and posterior of the K search): each cost
// is the one computed alone, bit for bit, and each agrees with the dense factorization; a model
// whose covariance is not positive definite costs +infinity without disturbing the others.
TEST(BlockLikelihood, ModelsTakenTogetherCostWhatEachCostsAlone) {
  std::mt19937_64 random(4);
  std::normal_distribution<double> normal;
  const double tau0 = 0.01;
  std::vector<BlockSeries> segments(2);
  segments[0].block_length = 4, segments[1].block_length = 16;
  segments[0].means.resize(300), segments[1].means.resize(77);
  for (BlockSeries& s : segments) {
    for (double& m : s.means) m = 0.05 * normal(random);
  }
  std::vector<NoiseModel> models;
  for (int i = 0; i < 11; ++i) models.push_back(model_qnk(1e-4 * i, 0.02, 1e-4 * std::pow(2.0, i)));
  NoiseModel broken = model_qnk(0, 0.02, 0);
  broken.value[kWhite] = std::numeric_limits<double>::quiet_NaN();
  models.insert(models.begin() + 5, broken);
  const std::vector<double> together = negative_log_likelihoods(segments, models, tau0);
  ASSERT_EQ(together.size(), models.size());
  for (std::size_t i = 0; i < models.size(); ++i) {
    const double alone = negative_log_likelihood(segments, models[i], tau0);
    EXPECT_EQ(std::memcmp(&together[i], &alone, sizeof alone), 0) << "model " << i;
    if (i == 5) {
      EXPECT_EQ(together[i], std::numeric_limits<double>::infinity());
      continue;
    }
    EXPECT_NEAR(together[i], dense_cost(segments, models[i], tau0), 1e-9 * std::fabs(together[i])) << "model " << i;
  }
}

TEST(BlockLikelihood, CramerRaoClosedFormEqualsDenseFisherInformation) {
  const double tau0 = 0.005, white_noise = 0.015, random_walk = 5e-3;
  const std::uint64_t samples = 80;
  const double white = white_noise * white_noise / tau0, step = random_walk * random_walk * tau0;
  const Eigen::Index n = samples - 1;
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(n, n), d_step = Eigen::MatrixXd::Identity(n, n), d_white = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    sigma(i, i) = 2 * white + step;
    d_white(i, i) = 2;
    if (i + 1 < n) sigma(i, i + 1) = sigma(i + 1, i) = -white, d_white(i, i + 1) = d_white(i + 1, i) = -1;
  }
  const Eigen::MatrixXd inverse = sigma.inverse();
  const Eigen::MatrixXd a = inverse * d_step, b = inverse * d_white;
  Eigen::Matrix2d fisher;
  fisher << 0.5 * (a * a).trace(), 0.5 * (a * b).trace(), 0.5 * (b * a).trace(), 0.5 * (b * b).trace();
  const double known = 0.5 * std::sqrt(1 / fisher(0, 0)) / step;
  const double joint = 0.5 * std::sqrt(fisher.inverse()(0, 0)) / step;
  EXPECT_NEAR(random_walk_cramer_rao_relative(white_noise, random_walk, tau0, samples, true) / known, 1, 1e-9);
  EXPECT_NEAR(random_walk_cramer_rao_relative(white_noise, random_walk, tau0, samples, false) / joint, 1, 1e-9);
  EXPECT_GT(joint, known);
}

// White noise + random walk as integers (1 LSB = 1e-6), K refined with N known.
TEST(BlockLikelihood, IntervalsCoverTheTrueRandomWalk) {
  const double tau0 = 0.005, white_noise = 0.019, random_walk = 5e-4, lsb = 1e-6;
  const std::size_t samples = 200 * 1800;
  const int seeds = 60;
  int covered = 0, identified = 0;
  double log_error = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937_64 random(static_cast<std::uint64_t>(seed));
    std::normal_distribution<double> normal;
    BlockMeans blocks;
    double bias = 0;
    for (std::size_t i = 0; i < samples; ++i) {
      bias += random_walk * std::sqrt(tau0) * normal(random);
      const double y = bias + white_noise / std::sqrt(tau0) * normal(random);
      blocks.push(static_cast<std::int64_t>(std::llround(y / lsb)));
    }
    const std::vector<BlockSeries> segments{block_series(blocks, lsb)};
    const LikelihoodEstimate k = random_walk_by_likelihood(segments, model_qnk(0, white_noise, 0), tau0);
    ASSERT_TRUE(k.applied);
    ASSERT_LE(k.random_walk.low, k.random_walk.estimate);
    ASSERT_GE(k.random_walk.high, k.random_walk.estimate);
    covered += random_walk >= k.random_walk.low && random_walk <= k.random_walk.high ? 1 : 0;
    identified += k.random_walk.identified ? 1 : 0;
    log_error += std::log(k.random_walk.estimate / random_walk);
  }
  // 95 % intervals: 60 runs cover 57 on average; fewer than 52 has probability < 0.3 %.
  EXPECT_GE(covered, 52);
  EXPECT_LE(covered, 60);
  EXPECT_GE(identified, seeds - 2);
  // The bound for 30 min is about 15 %; the mean of log errors over 60 runs is within 8 %.
  EXPECT_LT(std::fabs(log_error / seeds), 0.08);
  std::printf("covered %d of %d, identified %d, mean log error %+.3f\n", covered, seeds, identified, log_error / seeds);
}

TEST(BlockLikelihood, RandomWalkAbsentIsNotIdentified) {
  const double tau0 = 0.005, white_noise = 0.02, lsb = 1e-6;
  std::mt19937_64 random(11);
  std::normal_distribution<double> normal;
  BlockMeans blocks;
  for (std::size_t i = 0; i < 200 * 600; ++i) {
    blocks.push(static_cast<std::int64_t>(std::llround(white_noise / std::sqrt(tau0) * normal(random) / lsb)));
  }
  const LikelihoodEstimate k = random_walk_by_likelihood({block_series(blocks, lsb)}, model_qnk(0, white_noise, 0), tau0);
  ASSERT_TRUE(k.applied);
  // Usually not identified (the 95 % test rejects K = 0 wrongly 5 % of the time; seed 11 does not).
  EXPECT_FALSE(k.random_walk.identified);
  EXPECT_EQ(k.random_walk.low, 0);
  EXPECT_GT(k.random_walk.high, 0);
}

// The unified ordering's critical value against a brute-force Neyman construction: for each
// mu, the x of a fine grid sorted by t(x; mu) (the likelihood ratio to the best mu >= 0),
// accumulated until they hold the confidence.
TEST(UnifiedInterval, CriticalValueEqualsABruteForceConstruction) {
  for (double confidence : {0.9, 0.95}) {
    for (double mu : {0.0, 0.05, 0.2, 0.5, 0.9, 1.3, 1.7, 1.9, 2.5, 6.0}) {
      const double dx = 2e-4;
      std::vector<std::pair<double, double>> ordered;  // (t, probability of the bin)
      for (double x = -12; x < mu + 12; x += dx) {
        const double t = x >= 0 ? (x - mu) * (x - mu) : mu * mu - 2 * x * mu;
        ordered.emplace_back(t, std::exp(-0.5 * (x - mu) * (x - mu)) / std::sqrt(2 * std::numbers::pi) * dx);
      }
      std::sort(ordered.begin(), ordered.end());
      double mass = 0, critical = 0;
      for (const auto& [t, p] : ordered) {
        mass += p;
        critical = t;
        if (mass >= confidence) break;
      }
      EXPECT_NEAR(unified_critical_value(mu, confidence), critical, 2e-3) << confidence << " mu " << mu;
    }
    // Its ends: one-sided at mu = 0, two-sided from mu = z on.
    EXPECT_NEAR(unified_critical_value(0, confidence), chi_squared_quantile(2 * confidence - 1, 1), 1e-9);
    EXPECT_NEAR(unified_critical_value(3, confidence), chi_squared_quantile(confidence, 1), 1e-9);
  }
  EXPECT_NEAR(unified_critical_value(0, 0.95), 2.7055, 1e-4);
  EXPECT_NEAR(unified_critical_value(std::nan(""), 0.95), 2.7055, 1e-4);
}

TEST(BlockLikelihood, TooFewBlocksIsNotApplied) {
  BlockMeans blocks;
  for (int i = 0; i < 10; ++i) blocks.push(i);
  EXPECT_FALSE(random_walk_by_likelihood({block_series(blocks, 1.0)}, model_qnk(0, 1, 0), 0.01).applied);
}

}  // namespace
}  // namespace vimu::host::allan
