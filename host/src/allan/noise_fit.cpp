#include "vimu/host/allan/noise_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include <Eigen/Dense>

#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/chi_squared.hpp"
#include "vimu/host/allan/noise_terms.hpp"
#include "lag_tables.hpp"

namespace vimu::host::allan {
using namespace lag_tables;

namespace {
constexpr double kEigenvalueFloor = 1e-6;
}  // namespace

const char* noise_term_name(std::size_t term) { return term < kNoiseTerms ? term_info(kTextbookTerms[term]).name : "?"; }

const char* random_walk_method_name(RandomWalkMethod method) {
  return method == RandomWalkMethod::BlockLikelihood ? "block likelihood" : "variance-domain GLS";
}

std::array<double, kNoiseTerms> noise_basis(double tau) { return {3 / (tau * tau), 1 / tau, kFlickerAvarFactor, tau / 3, tau * tau / 2}; }

double NoiseModel::avar(double tau_s) const {
  const auto basis = noise_basis(tau_s);
  double sum = 0;
  for (std::size_t j = 0; j < kNoiseTerms; ++j) sum += value[j] * value[j] * basis[j];
  return sum;
}

double TauEstimate::adev() const { return std::sqrt(avar); }

namespace {

struct Prepared {
  std::vector<TauEstimate> taus;
  std::vector<LevelKernels> kernels;
};

Prepared prepare(const std::vector<LevelEstimate>& levels, double tau0, double scale) {
  Prepared p;
  for (const LevelEstimate& level : levels) {
    if (level.terms_overlapping < 2) continue;
    TauEstimate t;
    t.cluster_size = level.cluster_size;
    t.stride = level.stride;
    t.terms = level.terms_overlapping;
    t.tau_s = static_cast<double>(level.cluster_size) * tau0;
    t.avar = level.avar_overlapping * scale * scale;
    p.taus.push_back(t);
    p.kernels.push_back(level_kernels(level.cluster_size));
  }
  return p;
}

// Variance of the estimator at one level (exact lag weights M - |t|: `own`, its lag table
// with itself), and its EDF.
double level_edf(const CovarianceModel& model, const LevelKernels& k, const TauEstimate& t, const LagTable& own) {
  const long double terms = static_cast<long double>(t.terms);
  const long double c0 = model.cov(k, k, 0);
  const long double sum = own.sum_squared(model);
  if (sum <= 0 || c0 <= 0) return static_cast<double>(terms);
  return static_cast<double>(terms * terms * c0 * c0 / sum);
}

}  // namespace

// Lag tables for each pair i <= j of levels (row-major upper triangle) with the factor that
// scales each pair's sum, or (pairs = false) for each level with itself.
struct CovarianceCache::Tables {
  std::size_t n = 0;
  std::vector<LagTable> tables;
  std::vector<long double> scale;
};

namespace {

LagTable own_lag_table(const LevelKernels& k, const TauEstimate& t) {
  const long double terms = static_cast<long double>(t.terms);
  const long double step = static_cast<long double>(t.stride);
  return lag_table(k, k, step, [&](long double h) { return std::max<long double>(0, terms - std::fabs(h) / step); });
}

std::shared_ptr<const CovarianceCache::Tables> make_tables(const std::vector<TauEstimate>& taus, const std::vector<LevelKernels>& kernels,
                                                           bool pairs) {
  auto tables = std::make_shared<CovarianceCache::Tables>();
  tables->n = taus.size();
  for (std::size_t i = 0; i < tables->n; ++i) {
    if (!pairs) {
      tables->tables.push_back(own_lag_table(kernels[i], taus[i]));
      continue;
    }
    for (std::size_t j = i; j < tables->n; ++j) {
      const long double mi = kernels[i].m, mj = kernels[j].m;
      const long double si = static_cast<long double>(taus[i].stride), sj = static_cast<long double>(taus[j].stride);
      const long double ti = static_cast<long double>(taus[i].terms), tj = static_cast<long double>(taus[j].terms);
      if (i == j) {
        tables->tables.push_back(own_lag_table(kernels[i], taus[i]));
      } else {
        // Exact number of pairs (k on grid i, l = k + h on grid j); strides are powers of two.
        auto pair_count = [&](long double h) -> long double {
          const long double lo = std::max<long double>(0, -h);
          const long double hi = std::min((ti - 1) * si, (tj - 1) * sj - h);
          if (hi < lo) return 0;
          if (si >= sj) return std::floor(hi / si) - std::ceil(lo / si) + 1;
          const long double r = std::fmod(std::fmod(-h, sj) + sj, sj);  // k = r (mod s_j)
          return std::max<long double>(0, std::floor((hi - r) / sj) - std::ceil((lo - r) / sj) + 1);
        };
        tables->tables.push_back(lag_table(kernels[i], kernels[j], std::min(si, sj), pair_count));
      }
      // Cov(sum d_i^2 / (2 m_i^2 M_i), sum d_j^2 / (2 m_j^2 M_j)) = 2 sum_{k,l} c(l-k)^2 / (...)
      tables->scale.push_back(2 * mi * mi * ti * 2 * mj * mj * tj);
    }
  }
  return tables;
}

std::shared_ptr<const CovarianceCache::Tables> tables_for(CovarianceCache* cache, const std::vector<TauEstimate>& taus,
                                                          const std::vector<LevelKernels>& kernels, bool pairs) {
  return cache != nullptr ? cache->tables(taus, pairs) : make_tables(taus, kernels, pairs);
}

void attach_intervals(std::vector<TauEstimate>& taus, const std::vector<LevelKernels>& kernels, const CovarianceModel& model,
                      double confidence, const CovarianceCache::Tables& own) {
  const double alpha = 1 - confidence;
  for (std::size_t i = 0; i < taus.size(); ++i) {
    TauEstimate& t = taus[i];
    t.edf = level_edf(model, kernels[i], t, own.tables[i]);
    t.avar_low = t.avar * t.edf / chi_squared_quantile(1 - alpha / 2, t.edf);
    t.avar_high = t.avar * t.edf / chi_squared_quantile(alpha / 2, t.edf);
  }
}

// Covariance matrix of the AVAR estimates under the model.
Eigen::MatrixXd estimate_covariance(const CovarianceCache::Tables& tables, const CovarianceModel& model) {
  const auto n = static_cast<Eigen::Index>(tables.n);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
  std::size_t pair = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i; j < n; ++j, ++pair) {
      const long double value = 2 * tables.tables[pair].sum_squared(model) / tables.scale[pair];
      cov(i, j) = static_cast<double>(value);
      cov(j, i) = static_cast<double>(value);
    }
  }
  return cov;
}

struct SubsetSolution {
  bool valid = false;
  std::array<double, kNoiseTerms> theta{};  // squared parameters
  double residual = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd covariance;  // of theta over the subset's terms
  std::vector<std::size_t> terms;
};

// Least squares over one subset of terms in whitened coordinates (columns rescaled).
SubsetSolution solve_subset(const Eigen::MatrixXd& design, const Eigen::VectorXd& target, const std::vector<std::size_t>& terms,
                            bool require_positive) {
  SubsetSolution s;
  s.terms = terms;
  const auto k = static_cast<Eigen::Index>(terms.size());
  Eigen::MatrixXd a(design.rows(), k);
  Eigen::VectorXd column_scale(k);
  for (Eigen::Index c = 0; c < k; ++c) {
    a.col(c) = design.col(static_cast<Eigen::Index>(terms[static_cast<std::size_t>(c)]));
    column_scale(c) = a.col(c).norm();
    if (column_scale(c) <= 0) return s;
    a.col(c) /= column_scale(c);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < k) return s;
  const Eigen::VectorXd scaled = qr.solve(target);
  const Eigen::MatrixXd normal_inverse = (a.transpose() * a).ldlt().solve(Eigen::MatrixXd::Identity(k, k));
  s.covariance = Eigen::MatrixXd(k, k);
  for (Eigen::Index r = 0; r < k; ++r) {
    const double value = scaled(r) / column_scale(r);
    if (require_positive && !(value > 0)) return s;
    s.theta[terms[static_cast<std::size_t>(r)]] = value;
    for (Eigen::Index c = 0; c < k; ++c) s.covariance(r, c) = normal_inverse(r, c) / (column_scale(r) * column_scale(c));
  }
  s.residual = (a * scaled - target).squaredNorm();
  s.valid = true;
  return s;
}

}  // namespace

CovarianceCache::CovarianceCache() = default;
CovarianceCache::~CovarianceCache() = default;

std::shared_ptr<const CovarianceCache::Tables> CovarianceCache::tables(const std::vector<TauEstimate>& taus, bool pairs) {
  std::vector<std::uint64_t> key{pairs ? 1U : 0U};
  std::vector<LevelKernels> kernels;
  for (const TauEstimate& t : taus) {
    key.insert(key.end(), {t.cluster_size, t.stride, t.terms});
    kernels.push_back(level_kernels(t.cluster_size));
  }
  std::lock_guard lock(mutex_);
  auto& slot = made_[key];
  if (!slot) slot = make_tables(taus, kernels, pairs);
  return slot;
}

std::vector<TauEstimate> tau_estimates(const std::vector<LevelEstimate>& levels, double tau0_s, double scale, const NoiseModel& model,
                                       double confidence, CovarianceCache* cache) {
  Prepared p = prepare(levels, tau0_s, scale);
  const auto own = tables_for(cache, p.taus, p.kernels, false);
  attach_intervals(p.taus, p.kernels, covariance_model(model, tau0_s), confidence, *own);
  return p.taus;
}

namespace {

// The fit uses a few cluster sizes per octave: denser levels add little information and make
// the covariance matrix nearly singular.
std::vector<LevelEstimate> fit_levels(const std::vector<LevelEstimate>& levels, double levels_per_octave) {
  std::vector<LevelEstimate> selected;
  for (const LevelEstimate& level : levels) {
    const double position = std::log2(static_cast<double>(level.cluster_size)) * levels_per_octave;
    if (std::fabs(position - std::round(position)) < 0.5 / 8 || level.cluster_size == 1) {
      if (selected.empty() ||
          std::round(std::log2(static_cast<double>(selected.back().cluster_size)) * levels_per_octave) != std::round(position)) {
        selected.push_back(level);
      }
    }
  }
  return selected;
}

// Intervals: from the covariance of the squared parameters, mapped through sqrt; a term the
// best subset left out gets [0, how large it could be] from a refit with it, sign unconstrained.
void attach_parameter_intervals(const Eigen::MatrixXd& basis, const Eigen::VectorXd& observed, const Eigen::MatrixXd& whitening,
                                const SubsetSolution& best, const std::vector<std::size_t>& enabled, double confidence, FitResult& result) {
  const double quantile = std::sqrt(chi_squared_quantile(confidence, 1.0));  // two-sided normal
  const double one_sided = std::sqrt(chi_squared_quantile(2 * confidence - 1, 1.0));
  const Eigen::MatrixXd design = whitening * basis;
  const Eigen::VectorXd target = whitening * observed;
  for (std::size_t j : enabled) {
    ParameterEstimate& out = result.parameters[j];
    out.estimate = result.model.value[j];
    const auto in_best = std::find(best.terms.begin(), best.terms.end(), j);
    double theta = 0, sigma = 0;
    if (best.valid && in_best != best.terms.end()) {
      const auto index = static_cast<Eigen::Index>(in_best - best.terms.begin());
      theta = best.theta[j];
      sigma = std::sqrt(std::max(0.0, best.covariance(index, index)));
    } else {
      // Not in the fit: how large could it be? Refit with it, sign unconstrained.
      std::vector<std::size_t> terms = best.terms;
      terms.push_back(j);
      const SubsetSolution s = solve_subset(design, target, terms, false);
      if (s.valid) {
        theta = s.theta[j];
        sigma = std::sqrt(
            std::max(0.0, s.covariance(static_cast<Eigen::Index>(terms.size() - 1), static_cast<Eigen::Index>(terms.size() - 1))));
      }
    }
    out.identified = in_best != best.terms.end() && theta - quantile * sigma > 0;
    out.low = out.identified ? std::sqrt(theta - quantile * sigma) : 0;
    // Not identified: [0, high] with high the one-sided upper limit at the confidence, so that
    // it covers as often as an identified interval (the two-sided end covered 97.5 %).
    out.high = std::sqrt(std::max(0.0, theta + (out.identified ? quantile : one_sided) * sigma));
  }
}

// The variance-domain fit; the per-tau intervals under its model are left to the caller (false:
// no fit was possible, result.taus are the bare estimates).
bool fit_variance_domain(const std::vector<LevelEstimate>& levels, double tau0_s, double scale, const FitOptions& options,
                         FitResult& result) {
  const std::vector<LevelEstimate> selected = fit_levels(levels, options.fit_levels_per_octave);
  Prepared p = prepare(selected, tau0_s, scale);
  const auto n = static_cast<Eigen::Index>(p.taus.size());
  std::vector<std::size_t> enabled;
  for (std::size_t j = 0; j < kNoiseTerms; ++j) {
    if (options.enabled[j]) enabled.push_back(j);
  }
  if (n < static_cast<Eigen::Index>(enabled.size()) + 1 || enabled.empty()) {
    result.taus = p.taus;
    return false;
  }
  Eigen::MatrixXd basis(n, static_cast<Eigen::Index>(kNoiseTerms));
  Eigen::VectorXd observed(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto f = noise_basis(p.taus[static_cast<std::size_t>(i)].tau_s);
    for (std::size_t j = 0; j < kNoiseTerms; ++j) basis(i, static_cast<Eigen::Index>(j)) = f[j];
    observed(i) = p.taus[static_cast<std::size_t>(i)].avar;
  }

  // Start: relative-error weights (each tau counts alike).
  Eigen::MatrixXd whitening = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) whitening(i, i) = 1 / observed(i);
  SubsetSolution best;
  std::shared_ptr<const CovarianceCache::Tables> tables;  // made at the first GLS step, reused by the others
  for (int iteration = 0; iteration <= options.iterations; ++iteration) {
    const Eigen::MatrixXd design = whitening * basis;
    const Eigen::VectorXd target = whitening * observed;
    best = SubsetSolution{};
    for (unsigned mask = 1; mask < (1U << enabled.size()); ++mask) {
      std::vector<std::size_t> terms;
      for (std::size_t b = 0; b < enabled.size(); ++b) {
        if ((mask >> b) & 1U) terms.push_back(enabled[b]);
      }
      SubsetSolution s = solve_subset(design, target, terms, true);
      if (s.valid && s.residual < best.residual) best = s;
    }
    if (!best.valid) break;
    result.iterations = iteration;
    for (std::size_t j = 0; j < kNoiseTerms; ++j) result.model.value[j] = std::sqrt(std::max(0.0, best.theta[j]));
    result.chi_squared = best.residual;
    if (iteration == options.iterations) break;
    // Generalized least squares: whiten with the covariance the current model implies.
    // The neighbour cut-off and lag sampling can leave it slightly indefinite: clip the
    // spectrum before whitening (W = Lambda^-1/2 V^T, so W^T W = cov^-1).
    if (!tables) tables = tables_for(options.covariance_cache, p.taus, p.kernels, true);
    const Eigen::MatrixXd cov = estimate_covariance(*tables, covariance_model(result.model, tau0_s));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(cov);
    if (eigen.info() != Eigen::Success) break;
    const double floor = kEigenvalueFloor * eigen.eigenvalues().maxCoeff();
    const Eigen::VectorXd inverse_root = eigen.eigenvalues().cwiseMax(floor).cwiseSqrt().cwiseInverse();
    whitening = inverse_root.asDiagonal() * eigen.eigenvectors().transpose();
  }

  attach_parameter_intervals(basis, observed, whitening, best, enabled, options.confidence, result);
  result.random_walk_variance_domain = result.parameters[kRandomWalk];
  return true;
}

}  // namespace

FitResult fit_noise_model(const std::vector<LevelEstimate>& levels, double tau0_s, double scale, const FitOptions& options) {
  FitResult result;
  if (fit_variance_domain(levels, tau0_s, scale, options, result)) {
    result.taus = tau_estimates(levels, tau0_s, scale, result.model, options.confidence, options.covariance_cache);
  }
  return result;
}

FitResult fit_noise_model(const std::vector<LevelEstimate>& levels, const std::vector<BlockSeries>& segments, double tau0_s, double scale,
                          const FitOptions& options) {
  FitResult result;
  if (!fit_variance_domain(levels, tau0_s, scale, options, result)) return result;
  // The intervals per tau under the final model (once: the refinement may change it).
  const auto with_intervals = [&](FitResult& r) -> FitResult& {
    r.taus = tau_estimates(levels, tau0_s, scale, r.model, options.confidence, options.covariance_cache);
    return r;
  };
  const auto& p = result.parameters;
  const bool slow_terms_absent =
      (!options.enabled[kBiasInstability] || !p[kBiasInstability].identified) && (!options.enabled[kRateRamp] || !p[kRateRamp].identified);
  if (!options.refine_random_walk || !options.enabled[kRandomWalk] ||
      !(result.model.value[kWhite] > 0 || result.model.value[kQuantization] > 0) ||  // no fit, or no fast noise
      (!slow_terms_absent && p[kRandomWalk].identified)) {  // B or R beside an identified K: nothing to refine or bound
    return with_intervals(result);
  }
  const LikelihoodEstimate refined = random_walk_by_likelihood(segments, result.model, tau0_s, options.confidence);
  if (!refined.applied) return with_intervals(result);
  if (!slow_terms_absent) {
    // B or R took the long-tau power, so the fit's K bound is conditional on them being real;
    // a spurious B or R made it too tight (accel K covered 83 % of seeds). The likelihood takes
    // all of that power as K: the largest K the data allow, the honest bound of an unidentified K.
    ParameterEstimate& walk = result.parameters[kRandomWalk];
    if (!walk.identified) walk.high = std::max(walk.high, refined.random_walk.high);
    return with_intervals(result);
  }
  result.parameters[kRandomWalk] = refined.random_walk;
  result.model.value[kRandomWalk] = refined.random_walk.estimate;
  result.random_walk_method = RandomWalkMethod::BlockLikelihood;
  return with_intervals(result);
}

LineMethodResult fixed_slope_line_method(const std::vector<TauEstimate>& taus) {
  LineMethodResult r;
  if (taus.size() < 3) return r;
  double best_white = std::numeric_limits<double>::infinity();
  double best_walk = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i + 1 < taus.size(); ++i) {
    const double slope =
        (std::log(taus[i + 1].adev()) - std::log(taus[i - 1].adev())) / (std::log(taus[i + 1].tau_s) - std::log(taus[i - 1].tau_s));
    if (std::fabs(slope + 0.5) < best_white) {
      best_white = std::fabs(slope + 0.5);
      r.white_noise = taus[i].adev() * std::sqrt(taus[i].tau_s);  // line adev = N / sqrt(tau), at 1 s
      r.white_tau_s = taus[i].tau_s;
    }
    if (std::fabs(slope - 0.5) < best_walk) {
      best_walk = std::fabs(slope - 0.5);
      r.random_walk = taus[i].adev() * std::sqrt(3 / taus[i].tau_s);  // line adev = K sqrt(tau / 3), at 3 s
      r.walk_tau_s = taus[i].tau_s;
    }
  }
  return r;
}

}  // namespace vimu::host::allan
