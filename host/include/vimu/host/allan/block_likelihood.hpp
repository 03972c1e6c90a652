#pragma once
// Rate random walk K by exact Gaussian likelihood of block means.
//
// The variance-domain fit pins N to a fraction of a percent, but K lives in the top two or
// three octaves, where a handful of correlated AVAR estimates lose much of the information
// the data holds. The block means of a bounded history (block_means.hpp) keep it: their
// first differences are, under quantization + white noise + random walk, a stationary
// moving-average process of order 2 with known autocovariances, so the likelihood is exact
// and costs O(blocks) by a banded Cholesky factorization. With N and Q held at their
// variance-domain values, K's interval is the unified likelihood-ratio interval (Feldman-
// Cousins, chi_squared.hpp; K is "not identified" when K = 0 is inside it) and its
// estimate is the posterior mean under the
// Jeffreys prior, which removes most of the maximum-likelihood estimate's low bias when few
// octaves carry K (Monte Carlo in docs/allan.md).
//
// Bias instability and rate ramp have no finite-order form here: when either is identified,
// the refinement is not applied (see FitResult::random_walk_method).
//
// Also the Cramer-Rao bound for K under white noise + random walk, in closed form: the
// differenced samples have a tridiagonal Toeplitz covariance, whose eigenvectors are the
// sine basis, so the Fisher information is a sum over its eigenvalues.
#include <cstdint>
#include <vector>

#include "vimu/host/allan/block_means.hpp"
#include "vimu/host/allan/noise_fit.hpp"

namespace vimu::host::allan {

BlockSeries block_series(const BlockMeans& blocks, double scale);

// Autocovariance of consecutive-block-mean differences at lags 0, 1, 2 under the Q, N and K
// terms of `model` (exact for the discrete white + random-walk model; quantization as white
// angle noise at the block edges). y^2.
struct DifferenceCovariance {
  double lag0 = 0, lag1 = 0, lag2 = 0;
};
DifferenceCovariance difference_covariance(const NoiseModel& model, double tau0_s, std::uint64_t block_length);

// -log likelihood (without the constant n/2 log 2 pi) of every segment's differences;
// +infinity if the covariance is not positive definite.
double negative_log_likelihood(const std::vector<BlockSeries>& segments, const NoiseModel& model, double tau0_s);
// The same for several models, each exactly as alone: models are taken four at a time through
// the data, their independent computations interleaved.
std::vector<double> negative_log_likelihoods(const std::vector<BlockSeries>& segments, const std::vector<NoiseModel>& models,
                                             double tau0_s);

// Minimum differences for the refinement to be attempted.
inline constexpr std::size_t kMinimumDifferences = 32;

struct LikelihoodEstimate {
  bool applied = false;
  ParameterEstimate random_walk;  // estimate: Jeffreys posterior mean; low/high: unified likelihood ratio
  double maximum_likelihood = 0;
  std::size_t differences = 0;
};
// K from the likelihood with the other terms of `model` held fixed (B and R taken as 0).
LikelihoodEstimate random_walk_by_likelihood(const std::vector<BlockSeries>& segments, const NoiseModel& model, double tau0_s,
                                             double confidence = 0.95);

// Smallest possible standard deviation of an unbiased estimate of K, relative to K, from
// `samples` samples of white noise N plus random walk K (the first sample only sets the
// unknown initial bias). white_known: N given; otherwise estimated jointly.
double random_walk_cramer_rao_relative(double white_noise, double random_walk, double tau0_s, std::uint64_t samples, bool white_known);

}  // namespace vimu::host::allan
