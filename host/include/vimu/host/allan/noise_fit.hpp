#pragma once
// Noise parameters from Allan variances: the IEEE Std 952 terms fitted jointly by
// generalized least squares in the variance domain, with the covariance of the estimates
// computed from the model itself (the approach of the generalized method of wavelet
// moments), iterated; 95 % intervals for every parameter; equivalent degrees of freedom
// and chi-squared intervals per tau. Also the fixed-slope line method of kalibr_allan and
// allan_variance_ros, for comparison. Units: y is the measured quantity in SI (rad/s or
// m/s^2); Q in y s, N in y sqrt(s) (= y/sqrt(Hz)), B in y, K in y/sqrt(s), R in y/s.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "vimu/host/allan/noise_terms.hpp"
#include "vimu/host/allan/streaming_allan.hpp"

namespace vimu::host::allan {

// The textbook fit's terms, by index: which TermKind each is (its name, IEEE letter and units
// are the term table's, noise_terms.hpp).
enum NoiseTermIndex : std::size_t { kQuantization = 0, kWhite = 1, kBiasInstability = 2, kRandomWalk = 3, kRateRamp = 4 };
inline constexpr std::size_t kNoiseTerms = 5;
inline constexpr std::array<TermKind, kNoiseTerms> kTextbookTerms{TermKind::Quantization, TermKind::White, TermKind::BiasInstability,
                                                                  TermKind::RandomWalk, TermKind::RateRamp};
const char* noise_term_name(std::size_t term);

// AVAR(tau) = 3 Q^2 / tau^2 + N^2 / tau + (2 ln 2 / pi) B^2 + K^2 tau / 3 + R^2 tau^2 / 2.
struct NoiseModel {
  std::array<double, kNoiseTerms> value{};  // Q, N, B, K, R
  double avar(double tau_s) const;
};
// The basis functions f_j(tau) with AVAR = sum_j value_j^2 f_j(tau).
std::array<double, kNoiseTerms> noise_basis(double tau_s);

struct TauEstimate {
  std::uint64_t cluster_size = 0;
  std::uint64_t stride = 1;
  std::uint64_t terms = 0;
  double tau_s = 0;
  double avar = 0;                     // overlapping, y^2
  double edf = 0;                      // equivalent degrees of freedom under the model
  double avar_low = 0, avar_high = 0;  // 95 % chi-squared interval
  double adev() const;
};

// The model-free part of the estimates' covariance (each lag's weight and the kernels' cross
// sums) for one set of levels, made on first use and shared by every fit with the same levels
// (the six axes of one record): the fits then evaluate only the model's coefficients, with the
// same sums bit for bit. Thread-safe.
class CovarianceCache {
 public:
  struct Tables;
  CovarianceCache();
  ~CovarianceCache();
  CovarianceCache(const CovarianceCache&) = delete;
  CovarianceCache& operator=(const CovarianceCache&) = delete;
  // Every pair of the levels (pairs) or each level with itself.
  std::shared_ptr<const Tables> tables(const std::vector<TauEstimate>& taus, bool pairs);

 private:
  std::mutex mutex_;
  std::map<std::vector<std::uint64_t>, std::shared_ptr<const Tables>> made_;
};

// Scales raw estimates (raw units^2) to y^2 and attaches EDF and intervals under `model`
// (before a fit, pass a white-noise model: its EDF does not depend on the level of N).
std::vector<TauEstimate> tau_estimates(const std::vector<LevelEstimate>& levels, double tau0_s, double scale, const NoiseModel& model,
                                       double confidence = 0.95, CovarianceCache* cache = nullptr);

struct ParameterEstimate {
  double estimate = 0;       // in the units above
  double low = 0, high = 0;  // 95 % interval
  bool identified = false;   // false: the data cannot pin it down; `high` is an upper bound
};

struct FitOptions {
  std::array<bool, kNoiseTerms> enabled{true, true, true, true, true};
  int iterations = 8;
  double confidence = 0.95;
  // Of the estimator's levels, this many per octave enter the fit. 1 works best: with 2 or 4
  // the model covariance becomes nearly singular and the Monte Carlo results get worse.
  unsigned fit_levels_per_octave = 1;
  // K by exact likelihood of the block means when they are given (block_likelihood.hpp).
  bool refine_random_walk = true;
  // Optional: shared by the fits of channels with the same levels (not owned).
  CovarianceCache* covariance_cache = nullptr;
};

// Block means in SI units (y) of one gap-free segment (see block_means.hpp).
struct BlockSeries {
  std::vector<double> means;
  std::uint64_t block_length = 1;  // samples per block
};

enum class RandomWalkMethod {
  VarianceDomain,   // K from the generalized least squares fit of the AVARs
  BlockLikelihood,  // K by maximum likelihood of the block means, likelihood-ratio interval
};
const char* random_walk_method_name(RandomWalkMethod method);

struct FitResult {
  NoiseModel model;
  std::array<ParameterEstimate, kNoiseTerms> parameters{};
  std::vector<TauEstimate> taus;  // with EDF and intervals under the fitted model
  int iterations = 0;
  double chi_squared = 0;  // generalized residual, about the number of taus if the model fits
  RandomWalkMethod random_walk_method = RandomWalkMethod::VarianceDomain;
  ParameterEstimate random_walk_variance_domain;  // the variance-domain K, kept for comparison
};

FitResult fit_noise_model(const std::vector<LevelEstimate>& levels, double tau0_s, double scale, const FitOptions& options = {});
// The same, then K refined by the likelihood of the block means of every segment when the
// model allows (K enabled; B and R disabled or not identified; enough blocks).
FitResult fit_noise_model(const std::vector<LevelEstimate>& levels, const std::vector<BlockSeries>& segments, double tau0_s, double scale,
                          const FitOptions& options = {});

// kalibr_allan / allan_variance_ros style: the line of slope -1/2 through the ADEV point
// whose local slope is nearest -1/2, read at tau = 1 s (N); slope +1/2 read at 3 s (K).
struct LineMethodResult {
  double white_noise = 0;                  // N
  double random_walk = 0;                  // K
  double white_tau_s = 0, walk_tau_s = 0;  // where the lines touch the curve
};
LineMethodResult fixed_slope_line_method(const std::vector<TauEstimate>& taus);

}  // namespace vimu::host::allan
