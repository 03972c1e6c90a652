#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "model_fit_problem.hpp"
#include "vimu/host/allan/chi_squared.hpp"

namespace vimu::host::allan::model_fit_detail {
namespace {

// The model error the residuals ask for: the floor f >= 0 with sum r_i^2 / (v_i + f^2) = dof
// (0 when the model fits within the estimates' own variances v_i).
double model_error(const std::vector<double>& log_residual, const std::vector<double>& variance, std::size_t dof) {
  auto chi2 = [&](double f) {
    double total = 0;
    for (std::size_t i = 0; i < log_residual.size(); ++i) total += log_residual[i] * log_residual[i] / (variance[i] + f * f);
    return total;
  };
  if (dof == 0 || chi2(0) <= static_cast<double>(dof)) return 0;
  double low = 0, high = 1;
  while (chi2(high) > static_cast<double>(dof) && high < 1e3) high *= 2;
  for (int i = 0; i < 60; ++i) {
    const double mid = (low + high) / 2;
    (chi2(mid) > static_cast<double>(dof) ? low : high) = mid;
  }
  return high;
}

// var(log(chi2_v / v)) = trigamma(v / 2): the variance of a log AVAR estimate of v degrees of
// freedom (2 / v for large v; 1.64 at v = 2, where 2 / v says 1).
double log_chi_squared_variance(double edf) {
  double x = std::max(edf, 0.2) / 2, total = 0;
  while (x < 6) {
    total += 1 / (x * x);
    x += 1;
  }
  const double x2 = x * x;
  return total + 1 / x + 1 / (2 * x2) + 1 / (6 * x2 * x) - 1 / (30 * x2 * x2 * x) + 1 / (42 * x2 * x2 * x2 * x);
}

// A term's power spectral density per sample at normalized frequency nu (cycles per sample,
// two-sided), up to its level; sinusoids (deterministic) have none. Levels are set by
// matching term_avar (spectrum_levels), so that only the shapes need be right here.
double spectrum_shape(const Term& term, double nu, double tau0, unsigned filter) {
  const double s = std::sin(std::numbers::pi * nu);
  switch (term.kind) {
    case TermKind::White: {
      if (filter <= 1) return 1;
      const double f = std::sin(std::numbers::pi * nu * filter) / (filter * s);
      return f * f;
    }
    case TermKind::Rounding:
      return 1;
    case TermKind::Quantization:
      return 4 * s * s;
    case TermKind::RandomWalk:
      return 1 / (4 * s * s);
    case TermKind::BiasInstability:
      return 1 / nu;
    case TermKind::RateRamp:
      return 1 / (nu * nu * nu);
    case TermKind::GaussMarkov: {
      const double phi = std::exp(-tau0 / term.value[1]);
      return (1 - phi * phi) / (1 - 2 * phi * std::cos(2 * std::numbers::pi * nu) + phi * phi);
    }
    case TermKind::Oscillation: {  // the AR(1) line moved to +-f
      const double phi = std::exp(-tau0 / term.value[2]), f = term.value[1] * tau0;
      auto line = [phi](double x) { return (1 - phi * phi) / (1 - 2 * phi * std::cos(2 * std::numbers::pi * x) + phi * phi); };
      return (line(nu - f) + line(nu + f)) / 2;
    }
    case TermKind::Sinusoid:
      break;
  }
  return 0;
}

// |H_m(nu)|^2 = 2 sin^4(pi nu m) / (m^2 sin^2(pi nu)), AVAR(m) = integral of S |H_m|^2; where the
// grid cell holds a whole oscillation of sin^4 its mean 3/8 stands in (flagged `fast`).
struct AvarKernel {
  double value;
  bool fast;
};
AvarKernel avar_kernel(double m, double nu, double cell) {
  const double s = std::sin(std::numbers::pi * nu);
  const double envelope = 2 / (m * m * s * s);
  if (m * cell > 0.5) return {envelope * 0.375, true};
  const double q = std::sin(std::numbers::pi * nu * m);
  return {envelope * q * q * q * q, false};
}

// The Moore-Penrose inverse of a symmetric positive semi-definite matrix from its spectrum:
// directions whose eigenvalue is below the rounding of the largest (a parameter the curve does
// not feel) get no inverse, as a rank-revealing decomposition would drop them.
Eigen::MatrixXd symmetric_pseudo_inverse(const Eigen::MatrixXd& a) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(a);
  if (eigen.info() != Eigen::Success || !a.allFinite()) {  // no inverse: NaN, so no interval either
    return Eigen::MatrixXd::Constant(a.rows(), a.cols(), std::numeric_limits<double>::quiet_NaN());
  }
  const Eigen::VectorXd& lambda = eigen.eigenvalues();
  const double largest = lambda.size() > 0 ? lambda.cwiseAbs().maxCoeff() : 0.0;
  const double threshold = largest * static_cast<double>(a.rows()) * std::numeric_limits<double>::epsilon();
  Eigen::VectorXd inverse_lambda(lambda.size());
  for (Eigen::Index i = 0; i < lambda.size(); ++i) inverse_lambda(i) = lambda(i) > threshold ? 1.0 / lambda(i) : 0.0;
  return eigen.eigenvectors() * inverse_lambda.asDiagonal() * eigen.eigenvectors().transpose();
}

// The correlation of the log AVAR estimates between the used taus under `model`, from the
// estimates' asymptotic covariance 2/N * integral of S^2 |H_i|^2 |H_j|^2 (the quadratic-form
// (Whittle) approximation; it matches a Monte Carlo of white, random-walk and quantization
// noise to 0.03 at 1 to 4 octaves apart).
Eigen::MatrixXd log_avar_correlation(const Problem& problem, const Model& model) {
  const std::size_t n = problem.used.size();
  std::vector<double> m(n);
  for (std::size_t i = 0; i < n; ++i) m[i] = static_cast<double>((*problem.taus)[problem.used[i]].cluster_size);
  const std::size_t grid = 3000;
  const double low = 0.02 / m.back(), high = 0.5;
  const double step = std::log(high / low) / static_cast<double>(grid);
  // Spectrum levels: each stochastic term scaled so that its integral matches term_avar at m = 1
  // (at its own peak tau for the slow ones, where the grid resolves it best).
  std::vector<double> level(model.terms.size(), 0);
  for (std::size_t t = 0; t < model.terms.size(); ++t) {
    if (model.terms[t].kind == TermKind::Sinusoid) continue;
    const double m_ref = model.terms[t].kind == TermKind::GaussMarkov ? std::clamp(model.terms[t].value[1] / problem.tau0, 1.0, m.back())
                         : model.terms[t].kind == TermKind::RandomWalk || model.terms[t].kind == TermKind::RateRamp ||
                                 model.terms[t].kind == TermKind::BiasInstability
                             ? m.back()
                             : 1.0;
    double integral = 0;
    for (std::size_t k = 0; k < grid; ++k) {
      const double nu = low * std::exp((static_cast<double>(k) + 0.5) * step), cell = nu * step;
      integral += 2 * spectrum_shape(model.terms[t], nu, problem.tau0, model.filter_samples) * avar_kernel(m_ref, nu, cell).value * cell;
    }
    const double target = term_avar(model.terms[t], static_cast<std::uint64_t>(std::llround(m_ref)), problem.tau0, model.filter_samples);
    level[t] = integral > 0 ? target / integral : 0;
  }
  Eigen::MatrixXd kernel(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(grid));
  Eigen::VectorXd weight(static_cast<Eigen::Index>(grid));
  Eigen::VectorXd diagonal_extra = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < grid; ++k) {
    const double nu = low * std::exp((static_cast<double>(k) + 0.5) * step), cell = nu * step;
    double spectrum = 0;
    for (std::size_t t = 0; t < model.terms.size(); ++t)
      spectrum += level[t] * spectrum_shape(model.terms[t], nu, problem.tau0, model.filter_samples);
    const auto kk = static_cast<Eigen::Index>(k);
    weight(kk) = spectrum * spectrum * cell;
    for (std::size_t i = 0; i < n; ++i) {
      const AvarKernel h = avar_kernel(m[i], nu, cell);
      kernel(static_cast<Eigen::Index>(i), kk) = h.value;
      // The mean of sin^8 is 35/128, not (3/8)^2, where a tau meets itself.
      if (h.fast) diagonal_extra(static_cast<Eigen::Index>(i)) += weight(kk) * h.value * h.value * (35.0 / 128 / (0.375 * 0.375) - 1);
    }
  }
  Eigen::MatrixXd covariance = kernel * weight.asDiagonal() * kernel.transpose();
  covariance.diagonal() += diagonal_extra;
  Eigen::MatrixXd correlation(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < correlation.rows(); ++i) {
    for (Eigen::Index j = 0; j < correlation.cols(); ++j) {
      const double d = std::sqrt(covariance(i, i) * covariance(j, j));
      correlation(i, j) = i == j ? 1.0 : d > 0 ? std::clamp(covariance(i, j) / d, -1.0, 1.0) : 0.0;
    }
  }
  return correlation;
}

// Unweighted log AVAR of the model at every used tau.
Eigen::VectorXd log_model(const Problem& problem, const Layout& layout, const Eigen::VectorXd& theta) {
  const Model model = to_model(layout, theta, problem.rounding_lsb);
  Eigen::VectorXd out(static_cast<Eigen::Index>(problem.used.size()));
  for (std::size_t i = 0; i < problem.used.size(); ++i) {
    out(static_cast<Eigen::Index>(i)) = std::log(std::max(model.avar((*problem.taus)[problem.used[i]].cluster_size, problem.tau0), 1e-300));
  }
  return out;
}

// An oscillation's share of each AVAR is the power of the one realization the record holds,
// known only to var(log power) = T / D (D the record's length: D / T independent
// correlation times), which the estimates' degrees of freedom do not see: at short taus a
// narrow band dominates while thousands of clusters suggest precision. One rank-one
// covariance per oscillation, in proportion to its share of each tau's AVAR.
void add_realization_covariance(const Problem& problem, const Model& model, Eigen::MatrixXd& sigma) {
  const TauEstimate& first = (*problem.taus)[problem.used.front()];
  const double duration = static_cast<double>(first.terms * first.stride + 2 * first.cluster_size) * problem.tau0;
  const auto used = static_cast<Eigen::Index>(problem.used.size());
  for (const Term& term : model.terms) {
    if (term.kind != TermKind::Oscillation) continue;
    const double power_variance = std::min(term.value[2] / duration, 100.0);
    Eigen::VectorXd share(used);
    for (Eigen::Index i = 0; i < used; ++i) {
      const std::uint64_t m = (*problem.taus)[problem.used[static_cast<std::size_t>(i)]].cluster_size;
      share(i) = term_avar(term, m, problem.tau0, model.filter_samples) / model.avar(m, problem.tau0);
    }
    sigma += power_variance * share * share.transpose();
  }
}

// A parameter the curve does not feel (at a limit, or a term too small to matter) has no
// interval from derivatives; its bound is where the octave taus begin to exclude it.
double scan_bound(const Problem& problem, const Solution& solution, const std::vector<std::size_t>& octave, const Eigen::VectorXd& fitted,
                  const std::vector<double>& variance, double f2, double confidence, Eigen::Index k) {
  const double z2 = chi_squared_quantile(confidence, 1.0);
  auto excluded = [&](double log_value) {
    Eigen::VectorXd theta = solution.theta;
    theta(k) = log_value;
    const Eigen::VectorXd moved = log_model(problem, solution.layout, theta);
    double chi2 = 0;
    for (std::size_t i : octave) {
      const double d = moved(static_cast<Eigen::Index>(i)) - fitted(static_cast<Eigen::Index>(i));
      chi2 += d * d / (variance[i] + f2);
    }
    return chi2 > z2;
  };
  double low = solution.theta(k), high = 50;  // the fit's upper limit in log space
  if (!excluded(high)) return kInfinity;
  for (int i = 0; i < 60; ++i) {
    const double mid = (low + high) / 2;
    (excluded(mid) ? high : low) = mid;
  }
  return std::exp(high);
}

}  // namespace

// Intervals by the sandwich covariance of the fit as it is made: theta minimizes sum w_i r_i^2
// (the fit's weights W), the log AVAR estimates have covariance Sigma = s s' o rho (s_i^2 the
// estimate's own variance plus the model error the residuals ask for, rho their correlation
// under the fitted model), so Cov(theta) = A^-1 J'W Sigma W J A^-1 with A = J'WJ. Dense taus
// are thus counted as the correlated numbers they are, and misfit widens every interval.
std::vector<TermEstimate> intervals(const Problem& problem, const Solution& solution, double confidence, GoodnessOfFit& goodness) {
  // The model error, from one tau per octave (nearly independent there).
  std::vector<std::size_t> octave;
  double next = -kInfinity;
  for (std::size_t i = 0; i < problem.used.size(); ++i) {
    const double position = std::log2((*problem.taus)[problem.used[i]].tau_s);
    if (position < next) continue;
    next = std::floor(position) + 1;
    octave.push_back(i);
  }
  const Eigen::Index n = solution.theta.size();
  const Eigen::VectorXd fitted = log_model(problem, solution.layout, solution.theta);
  std::vector<double> variance(problem.used.size());
  for (std::size_t i = 0; i < problem.used.size(); ++i) variance[i] = log_chi_squared_variance((*problem.taus)[problem.used[i]].edf);
  std::vector<double> octave_residual, octave_variance;
  goodness.chi_squared = 0;
  for (std::size_t i : octave) {
    octave_residual.push_back(fitted(static_cast<Eigen::Index>(i)) - problem.log_measured[i]);
    octave_variance.push_back(variance[i]);
    goodness.chi_squared += octave_residual.back() * octave_residual.back() / variance[i];
  }
  goodness.dof = static_cast<Eigen::Index>(octave.size()) > n ? octave.size() - static_cast<std::size_t>(n) : 0;
  goodness.model_error = model_error(octave_residual, octave_variance, goodness.dof);
  const double f2 = goodness.model_error * goodness.model_error;

  const auto used = static_cast<Eigen::Index>(problem.used.size());
  Eigen::MatrixXd jacobian(used, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXd shifted = solution.theta;
    shifted(j) += 1e-6;
    jacobian.col(j) = (log_model(problem, solution.layout, shifted) - fitted) / 1e-6;
  }
  const Model model = to_model(solution.layout, solution.theta, problem.rounding_lsb);
  const Eigen::MatrixXd rho = log_avar_correlation(problem, model);
  Eigen::VectorXd sd(used), w(used);
  for (Eigen::Index i = 0; i < used; ++i) {
    sd(i) = std::sqrt(variance[static_cast<std::size_t>(i)] + f2);
    w(i) = problem.weight[static_cast<std::size_t>(i)] * problem.weight[static_cast<std::size_t>(i)];
  }
  Eigen::MatrixXd sigma = sd.asDiagonal() * rho * sd.asDiagonal();
  add_realization_covariance(problem, model, sigma);
  const Eigen::MatrixXd wj = w.asDiagonal() * jacobian;
  const Eigen::MatrixXd a = jacobian.transpose() * wj;
  const Eigen::MatrixXd a_inverse = symmetric_pseudo_inverse(a);
  const Eigen::MatrixXd covariance = a_inverse * (wj.transpose() * sigma * wj) * a_inverse;

  const double column_scale = jacobian.colwise().norm().maxCoeff();
  const double z = std::sqrt(chi_squared_quantile(confidence, 1.0));
  std::vector<TermEstimate> out;
  Eigen::Index k = 0;
  for (std::size_t t = 0; t < solution.layout.kinds.size(); ++t) {
    TermEstimate e;
    e.term = model.terms[t];
    for (std::size_t p = 0; p < term_info(e.term.kind).parameters; ++p, ++k) {
      // std::max(0.0, NaN) would be 0, a zero-width interval: a NaN variance stays NaN.
      const double sigma_k = std::isnan(covariance(k, k)) ? covariance(k, k) : std::sqrt(std::max(0.0, covariance(k, k)));
      const bool felt = jacobian.col(k).norm() > 1e-6 * column_scale;
      ParameterEstimate& q = e.interval[p];
      q.estimate = e.term.value[p];
      // Identified: the data pin it within a factor of 100 either way (the term itself
      // survived the backward steps, so the fit needs it).
      q.identified = felt && std::isfinite(sigma_k) && z * sigma_k < std::log(100.0);
      if (q.identified) {
        q.low = std::exp(solution.theta(k) - z * sigma_k);
        q.high = std::exp(solution.theta(k) + z * sigma_k);
      } else {
        q.low = 0;
        // A linearized bound beyond the fit's own limit (e^50) says no more than "unbounded".
        const double linearized = solution.theta(k) + z * sigma_k < 50 ? std::exp(solution.theta(k) + z * sigma_k) : kInfinity;
        const double scanned = scan_bound(problem, solution, octave, fitted, variance, f2, confidence, k);
        q.high = felt ? std::max(linearized, scanned) : scanned;
      }
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace vimu::host::allan::model_fit_detail
