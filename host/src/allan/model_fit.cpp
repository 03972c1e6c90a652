#include "vimu/host/allan/model_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <utility>

#include <Eigen/Dense>

#include "vimu/host/allan/chi_squared.hpp"

namespace vimu::host::allan {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Layout {
  std::vector<TermKind> kinds;  // fitted terms, in order
  unsigned filter = 1;
};

struct Problem {
  const std::vector<TauEstimate>* taus = nullptr;
  double tau0 = 0;
  std::vector<std::size_t> used;  // taus that enter the fit
  std::vector<double> weight;     // per used tau
  std::vector<double> log_measured;
  double rounding_lsb = 0;
  // Limits of the nonlinear parameters (log space is unbounded otherwise).
  double min_time = 0, max_time = 0, min_frequency = 0, max_frequency = 0;
  // Oscillations from a 600th of the rate: slower bands are Gauss-Markov-like in ADEV, and
  // their closed form needs long double (noise_terms.cpp), which the search cannot afford.
  double min_oscillation_frequency = 0;
};

Model to_model(const Layout& layout, const Eigen::VectorXd& theta, double rounding_lsb) {
  Model model;
  model.filter_samples = layout.filter;
  Eigen::Index k = 0;
  for (TermKind kind : layout.kinds) {
    Term term{kind, {}};
    for (std::size_t p = 0; p < term_info(kind).parameters; ++p) term.value[p] = std::exp(theta(k++));
    model.terms.push_back(term);
  }
  if (rounding_lsb > 0) model.terms.push_back({TermKind::Rounding, {rounding_lsb, 0}});
  return model;
}

// Keeps correlation times and frequencies where the data can say something about them.
void clamp(const Problem& problem, const Layout& layout, Eigen::VectorXd& theta) {
  Eigen::Index k = 0;
  for (TermKind kind : layout.kinds) {
    if (kind == TermKind::GaussMarkov) theta(k + 1) = std::clamp(theta(k + 1), std::log(problem.min_time), std::log(problem.max_time));
    if (kind == TermKind::Sinusoid) {
      theta(k + 1) = std::clamp(theta(k + 1), std::log(problem.min_frequency), std::log(problem.max_frequency));
    }
    if (kind == TermKind::Oscillation) {
      theta(k + 1) = std::clamp(theta(k + 1), std::log(problem.min_oscillation_frequency), std::log(problem.max_frequency));
    }
    if (kind == TermKind::Oscillation) theta(k + 2) = std::clamp(theta(k + 2), std::log(problem.min_time), std::log(problem.max_time));
    for (std::size_t p = 0; p < term_info(kind).parameters; ++p) theta(k + static_cast<Eigen::Index>(p)) = std::clamp(theta(k + static_cast<Eigen::Index>(p)), -200.0, 50.0);
    k += term_info(kind).parameters;
  }
}

// Each term's AVAR at each used tau, one row per term in the model's order (rounding last),
// so that summing a column in row order is Model::avar bit for bit. Cost: terms x taus
// term_avar calls.
Eigen::MatrixXd term_table(const Problem& problem, const Model& model) {
  Eigen::MatrixXd table(static_cast<Eigen::Index>(model.terms.size()), static_cast<Eigen::Index>(problem.used.size()));
  for (std::size_t i = 0; i < problem.used.size(); ++i) {
    const std::uint64_t m = (*problem.taus)[problem.used[i]].cluster_size;
    for (std::size_t t = 0; t < model.terms.size(); ++t) {
      table(static_cast<Eigen::Index>(t), static_cast<Eigen::Index>(i)) = term_avar(model.terms[t], m, problem.tau0, model.filter_samples);
    }
  }
  return table;
}

// The weighted log residuals of a term table; with `row`, term `replaced`'s row swapped for it.
Eigen::VectorXd table_residuals(const Problem& problem, const Eigen::MatrixXd& table, Eigen::Index replaced = -1,
                                const Eigen::VectorXd* row = nullptr) {
  Eigen::VectorXd r(table.cols());
  for (Eigen::Index i = 0; i < table.cols(); ++i) {
    double total = 0;
    for (Eigen::Index t = 0; t < table.rows(); ++t) total += t == replaced ? (*row)(i) : table(t, i);
    const auto u = static_cast<std::size_t>(i);
    r(i) = (std::log(std::max(total, 1e-300)) - problem.log_measured[u]) * problem.weight[u];
  }
  return r;
}

Eigen::VectorXd residuals(const Problem& problem, const Layout& layout, const Eigen::VectorXd& theta) {
  return table_residuals(problem, term_table(problem, to_model(layout, theta, problem.rounding_lsb)));
}

// The forward-difference Jacobian of the residuals in theta's columns from `first_free` on:
// each column recomputes only the term its parameter belongs to (the same values and sums
// as recomputing the whole model, at 1 / terms of the cost).
Eigen::MatrixXd residual_jacobian(const Problem& problem, const Layout& layout, const Eigen::VectorXd& theta, const Model& model,
                                  const Eigen::MatrixXd& table, const Eigen::VectorXd& r, Eigen::Index first_free) {
  constexpr double kStep = 1e-6;
  Eigen::MatrixXd jacobian(r.size(), theta.size() - first_free);
  Eigen::Index k = 0;
  for (std::size_t t = 0; t < layout.kinds.size(); ++t) {
    for (std::size_t p = 0; p < term_info(layout.kinds[t]).parameters; ++p, ++k) {
      if (k < first_free) continue;
      Term shifted = model.terms[t];
      shifted.value[p] = std::exp(theta(k) + kStep);
      Eigen::VectorXd row(table.cols());
      for (Eigen::Index i = 0; i < table.cols(); ++i) {
        row(i) = term_avar(shifted, (*problem.taus)[problem.used[static_cast<std::size_t>(i)]].cluster_size, problem.tau0, model.filter_samples);
      }
      jacobian.col(k - first_free) = (table_residuals(problem, table, static_cast<Eigen::Index>(t), &row) - r) / kStep;
    }
  }
  return jacobian;
}

struct Solution {
  Layout layout;
  Eigen::VectorXd theta;
  double cost = kInfinity;  // sum of squared weighted residuals
  double aic() const { return cost + 2.0 * static_cast<double>(theta.size()); }
};

// Parameters from `first_free` on move; the others stay (a cheap screening of a new term).
Solution levenberg_marquardt(const Problem& problem, const Layout& layout, Eigen::VectorXd theta, Eigen::Index first_free = 0) {
  clamp(problem, layout, theta);
  Model model = to_model(layout, theta, problem.rounding_lsb);
  Eigen::MatrixXd table = term_table(problem, model);
  Eigen::VectorXd r = table_residuals(problem, table);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  const Eigen::Index n = theta.size() - first_free;
  for (int iteration = 0; iteration < 100 && n > 0; ++iteration) {
    const Eigen::MatrixXd jacobian = residual_jacobian(problem, layout, theta, model, table, r, first_free);
    const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      Eigen::MatrixXd damped = normal;
      for (Eigen::Index j = 0; j < n; ++j) damped(j, j) += lambda * std::max(normal(j, j), 1e-12);
      Eigen::VectorXd candidate = theta;
      candidate.tail(n) -= damped.ldlt().solve(gradient);
      clamp(problem, layout, candidate);
      Model candidate_model = to_model(layout, candidate, problem.rounding_lsb);
      Eigen::MatrixXd candidate_table = term_table(problem, candidate_model);
      const Eigen::VectorXd candidate_r = table_residuals(problem, candidate_table);
      const double candidate_cost = candidate_r.squaredNorm();
      if (std::isfinite(candidate_cost) && candidate_cost < cost) {
        const double gain = cost - candidate_cost;
        theta = candidate;
        model = std::move(candidate_model);
        table = std::move(candidate_table);
        r = candidate_r;
        cost = candidate_cost;
        lambda = std::max(lambda / 3, 1e-9);
        improved = true;
        if (gain < 1e-9 * (1 + cost)) iteration = 1000;
      } else {
        lambda *= 4;
      }
    }
    if (!improved) break;
  }
  return {layout, theta, cost};
}

// The measured excess over the current model at its local maxima: where a new bump belongs.
struct Excess {
  double tau = 0;
  double avar = 0;  // measured - model
};
std::vector<Excess> excess_peaks(const Problem& problem, const Solution& current) {
  const Model model = to_model(current.layout, current.theta, problem.rounding_lsb);
  std::vector<double> ratio(problem.used.size());
  for (std::size_t i = 0; i < problem.used.size(); ++i) {
    const TauEstimate& t = (*problem.taus)[problem.used[i]];
    ratio[i] = problem.log_measured[i] - std::log(std::max(model.avar(t.cluster_size, problem.tau0), 1e-300));
  }
  std::vector<Excess> peaks;
  for (std::size_t i = 0; i < ratio.size(); ++i) {
    const bool left = i == 0 || ratio[i] >= ratio[i - 1];
    const bool right = i + 1 == ratio.size() || ratio[i] >= ratio[i + 1];
    if (!left || !right || ratio[i] <= 0) continue;
    const TauEstimate& t = (*problem.taus)[problem.used[i]];
    peaks.push_back({t.tau_s, t.avar * (1 - std::exp(-ratio[i]))});
  }
  std::sort(peaks.begin(), peaks.end(), [](const Excess& a, const Excess& b) { return a.avar > b.avar; });
  if (peaks.size() > 3) peaks.resize(3);
  return peaks;
}

// The current model with one more term: `screen` moves only the new term's parameters.
Solution add_term(const Problem& problem, const Solution& current, TermKind kind, std::array<double, kMaxTermParameters> start,
                  bool screen = false) {
  Layout layout = current.layout;
  layout.kinds.push_back(kind);
  Eigen::VectorXd theta(current.theta.size() + term_info(kind).parameters);
  theta.head(current.theta.size()) = current.theta;
  for (std::size_t p = 0; p < term_info(kind).parameters; ++p) {
    theta(current.theta.size() + static_cast<Eigen::Index>(p)) = std::log(std::max(start[p], 1e-300));
  }
  return levenberg_marquardt(problem, layout, theta, screen ? current.theta.size() : 0);
}

// The current layout and parameters without term `index`.
std::pair<Layout, Eigen::VectorXd> without_term(const Solution& current, std::size_t index) {
  Layout layout = current.layout;
  Eigen::VectorXd theta(current.theta.size() - term_info(layout.kinds[index]).parameters);
  Eigen::Index from = 0, to = 0;
  for (std::size_t t = 0; t < layout.kinds.size(); ++t) {
    const auto count = static_cast<Eigen::Index>(term_info(layout.kinds[t]).parameters);
    if (t != index) {
      theta.segment(to, count) = current.theta.segment(from, count);
      to += count;
    }
    from += count;
  }
  layout.kinds.erase(layout.kinds.begin() + static_cast<std::ptrdiff_t>(index));
  return {layout, theta};
}

Solution remove_term(const Problem& problem, const Solution& current, std::size_t index) {
  const auto [layout, theta] = without_term(current, index);
  return levenberg_marquardt(problem, layout, theta);
}

std::size_t count_kind(const Layout& layout, TermKind kind) {
  return static_cast<std::size_t>(std::count(layout.kinds.begin(), layout.kinds.end(), kind));
}

// One forward step: the best single addition, if it pays. Every candidate is screened with
// only its own parameters free; the best few are then fitted with all parameters.
bool forward_step(const Problem& problem, const ModelFitOptions& options, Solution& current) {
  struct Candidate {
    Solution screened;
    TermKind kind;
  };
  std::vector<Candidate> candidates;
  auto consider = [&](TermKind kind, std::array<double, kMaxTermParameters> start) {
    candidates.push_back({add_term(problem, current, kind, start, true), kind});
  };
  const std::vector<Excess> peaks = excess_peaks(problem, current);
  const TauEstimate& last = (*problem.taus)[problem.used.back()];
  if (count_kind(current.layout, TermKind::GaussMarkov) < options.max_gauss_markov) {
    for (const Excess& e : peaks) consider(TermKind::GaussMarkov, {std::sqrt(e.avar) / 0.62, e.tau / 1.89});
  }
  if (count_kind(current.layout, TermKind::Sinusoid) < options.max_sinusoids) {
    for (const Excess& e : peaks) consider(TermKind::Sinusoid, {std::sqrt(e.avar) / 0.725, 0.371 / e.tau, 0});
  }
  if (count_kind(current.layout, TermKind::Oscillation) < options.max_oscillations) {
    // A peak's tone, as a band a few of its periods wide in time.
    for (const Excess& e : peaks) {
      if (0.371 / e.tau < problem.min_oscillation_frequency) continue;
      consider(TermKind::Oscillation, {std::sqrt(e.avar) / 0.725 / std::sqrt(2.0), 0.371 / e.tau, 8 * e.tau});
    }
  }
  const double largest = peaks.empty() ? last.avar * 0.1 : peaks.front().avar;
  for (TermKind kind : {TermKind::BiasInstability, TermKind::RateRamp, TermKind::RandomWalk, TermKind::Quantization}) {
    if (count_kind(current.layout, kind) > 0) continue;
    if (options.finite_state_only && (kind == TermKind::BiasInstability || kind == TermKind::RateRamp)) continue;
    std::array<double, kMaxTermParameters> start{};
    switch (kind) {
      case TermKind::BiasInstability: start[0] = std::sqrt(largest / 0.44); break;
      case TermKind::RateRamp: start[0] = std::sqrt(2 * last.avar * 0.1) / last.tau_s; break;
      case TermKind::RandomWalk: start[0] = std::sqrt(3 * last.avar * 0.1 / last.tau_s); break;
      default: start[0] = std::sqrt(largest) * problem.tau0; break;
    }
    consider(kind, start);
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.screened.aic() < b.screened.aic(); });
  Solution best;
  for (std::size_t i = 0; i < candidates.size() && i < 3; ++i) {
    const Solution s = levenberg_marquardt(problem, candidates[i].screened.layout, candidates[i].screened.theta);
    if (s.aic() < best.aic()) best = s;
  }
  if (!(best.aic() < current.aic() - options.aic_step)) return false;
  current = best;
  return true;
}

// The cost without term `index`, the others as they are (an upper bound of the refit's).
double cost_without(const Problem& problem, const Solution& current, std::size_t index) {
  const auto [layout, theta] = without_term(current, index);
  return residuals(problem, layout, theta).squaredNorm();
}

// Backward steps: drop every term (but white) the fit does not need. Terms whose removal
// alone costs far more than they save are kept without a refit.
void backward_steps(const Problem& problem, Solution& current) {
  for (bool dropped = true; dropped;) {
    dropped = false;
    for (std::size_t t = 0; t < current.layout.kinds.size(); ++t) {
      if (current.layout.kinds[t] == TermKind::White) continue;
      const double saved = 2.0 * term_info(current.layout.kinds[t]).parameters;
      if (cost_without(problem, current, t) - current.cost > 20 * saved + 50) continue;
      const Solution without = remove_term(problem, current, t);
      if (without.aic() <= current.aic()) {
        current = without;
        dropped = true;
        break;
      }
    }
  }
}

Solution base_model(const Problem& problem, unsigned filter) {
  // White noise from the short taus, then Q and K if they help.
  double white = 0;
  for (std::size_t i = 0; i < problem.used.size() && i < 8; ++i) {
    const TauEstimate& t = (*problem.taus)[problem.used[i]];
    white = std::max(white, std::sqrt(t.avar * t.tau_s));
  }
  Eigen::VectorXd theta(1);
  theta(0) = std::log(white);
  Solution current = levenberg_marquardt(problem, Layout{{TermKind::White}, filter}, theta);
  const TauEstimate& last = (*problem.taus)[problem.used.back()];
  for (TermKind kind : {TermKind::RandomWalk, TermKind::Quantization}) {
    const double start = kind == TermKind::RandomWalk ? std::sqrt(3 * last.avar * 0.1 / last.tau_s) : white * std::sqrt(problem.tau0) * 0.1;
    const Solution with = add_term(problem, current, kind, {start, 0});
    if (with.aic() < current.aic()) current = with;
  }
  return current;
}

Solution with_filter(const Problem& problem, const Solution& current, unsigned filter) {
  Layout layout = current.layout;
  layout.filter = filter;
  return levenberg_marquardt(problem, layout, current.theta);
}

// The output filter from the base model, the terms by forward and backward steps, then the
// filter again for the final terms (and the steps once more if it changed).
Solution select_model(const Problem& problem, const ModelFitOptions& options) {
  const unsigned filters = std::max(1U, options.max_filter_samples);
  Solution current;
  for (unsigned filter = 1; filter <= filters; ++filter) {
    const Solution s = base_model(problem, filter);
    if (s.aic() < current.aic()) current = s;
  }
  for (int round = 0; round < 2; ++round) {
    while (forward_step(problem, options, current)) {
    }
    backward_steps(problem, current);
    const unsigned before = current.layout.filter;
    for (unsigned filter = 1; filter <= filters; ++filter) {
      if (filter == current.layout.filter) continue;
      const Solution s = with_filter(problem, current, filter);
      if (s.aic() < current.aic()) current = s;
    }
    if (current.layout.filter == before) break;
  }
  return current;
}

void attach_curve(ModelFit& fit, const std::vector<TauEstimate>& taus, double tau0_s) {
  fit.fit_avar.resize(taus.size());
  fit.contributions.assign(fit.model.terms.size(), std::vector<double>(taus.size()));
  for (std::size_t i = 0; i < taus.size(); ++i) {
    fit.fit_avar[i] = fit.model.avar(taus[i].cluster_size, tau0_s);
    for (std::size_t t = 0; t < fit.model.terms.size(); ++t) {
      fit.contributions[t][i] = term_avar(fit.model.terms[t], taus[i].cluster_size, tau0_s, fit.model.filter_samples);
    }
  }
}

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
    case TermKind::Rounding: return 1;
    case TermKind::Quantization: return 4 * s * s;
    case TermKind::RandomWalk: return 1 / (4 * s * s);
    case TermKind::BiasInstability: return 1 / nu;
    case TermKind::RateRamp: return 1 / (nu * nu * nu);
    case TermKind::GaussMarkov: {
      const double phi = std::exp(-tau0 / term.value[1]);
      return (1 - phi * phi) / (1 - 2 * phi * std::cos(2 * std::numbers::pi * nu) + phi * phi);
    }
    case TermKind::Oscillation: {  // the AR(1) line moved to +-f
      const double phi = std::exp(-tau0 / term.value[2]), f = term.value[1] * tau0;
      auto line = [phi](double x) { return (1 - phi * phi) / (1 - 2 * phi * std::cos(2 * std::numbers::pi * x) + phi * phi); };
      return (line(nu - f) + line(nu + f)) / 2;
    }
    case TermKind::Sinusoid: break;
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
    for (std::size_t t = 0; t < model.terms.size(); ++t) spectrum += level[t] * spectrum_shape(model.terms[t], nu, problem.tau0, model.filter_samples);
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

  // A parameter the curve does not feel (at a limit, or a term too small to matter) has no
  // interval from derivatives; its bound is where the octave taus begin to exclude it.
  auto scan_bound = [&](Eigen::Index k) {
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
  };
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
        q.high = felt ? std::max(linearized, scan_bound(k)) : scan_bound(k);
      }
    }
    out.push_back(e);
  }
  return out;
}

// The weighted problem over the taus with enough degrees of freedom (empty used: too few).
Problem make_problem(const std::vector<TauEstimate>& taus, double tau0_s, const ModelFitOptions& options) {
  Problem problem;
  problem.taus = &taus;
  problem.tau0 = tau0_s;
  problem.rounding_lsb = options.rounding_lsb;
  for (std::size_t i = 0; i < taus.size(); ++i) {
    const TauEstimate& t = taus[i];
    if (t.edf < 2 || !(t.avar > 0)) continue;
    problem.used.push_back(i);
    // The estimate's own variance, capped so that the long taus (few degrees of freedom) still
    // shape the curve, plus the model-error floor.
    const double statistical = std::min(2 / t.edf, options.statistical_cap * options.statistical_cap);
    problem.weight.push_back(1 / std::sqrt(statistical + options.model_error_floor * options.model_error_floor));
    problem.log_measured.push_back(std::log(t.avar));
  }
  if (problem.used.size() < 6) {
    problem.used.clear();
    return problem;
  }
  const double tau_max = taus[problem.used.back()].tau_s;
  problem.min_time = 2 * tau0_s;  // faster correlation is the output filter's
  problem.max_time = 100 * tau_max;
  problem.min_frequency = 1 / (100 * tau_max);
  problem.max_frequency = 0.5 / tau0_s;
  problem.min_oscillation_frequency = 1 / (600 * tau0_s);
  return problem;
}

// The solution's model, intervals, curve and goodness.
ModelFit finish_fit(const Problem& problem, const Solution& best, const std::vector<TauEstimate>& taus, double tau0_s,
                    const ModelFitOptions& options) {
  ModelFit fit;
  if (!std::isfinite(best.cost)) return fit;
  fit.valid = true;
  fit.model = to_model(best.layout, best.theta, problem.rounding_lsb);
  fit.structure = fit.model.describe();
  fit.aic = best.aic();
  fit.terms = intervals(problem, best, options.confidence, fit.goodness);
  if (options.rounding_lsb > 0) {
    TermEstimate rounding;
    rounding.term = fit.model.terms.back();
    rounding.interval[0] = {options.rounding_lsb, options.rounding_lsb, options.rounding_lsb, true};
    fit.terms.push_back(rounding);
  }
  attach_curve(fit, taus, tau0_s);
  const GoodnessOfFit statistics = fit.goodness;
  fit.goodness = goodness_of_fit(taus, fit.fit_avar);
  fit.goodness.chi_squared = statistics.chi_squared;
  fit.goodness.dof = statistics.dof;
  fit.goodness.model_error = statistics.model_error;
  return fit;
}

}  // namespace

// The fit / measured ADEV band a right model keeps at one tau: [0.77, 1.3] (model error),
// or where the estimate's own 99.9 % interval is wider (edf 10 to about 60), that interval.
std::pair<double, double> ratio_band(double edf) {
  constexpr double kTail = 0.0005;
  const double low = std::sqrt(edf / chi_squared_quantile(1 - kTail, edf));
  const double high = std::sqrt(edf / chi_squared_quantile(kTail, edf));
  return {std::min(0.77, low), std::max(1.3, high)};
}

GoodnessOfFit goodness_of_fit(const std::vector<TauEstimate>& taus, const std::vector<double>& fit_avar) {
  GoodnessOfFit g;
  g.ratio_min = kInfinity;
  g.ratio_max = 0;
  for (std::size_t i = 0; i < taus.size() && i < fit_avar.size(); ++i) {
    const TauEstimate& t = taus[i];
    if (t.edf < 2 || !(t.avar > 0)) continue;
    ++g.taus;
    const double ratio = std::sqrt(fit_avar[i] / t.avar);
    if (t.edf >= 10) {  // where the estimate itself is good to better than about +-45 %
      g.ratio_min = std::min(g.ratio_min, ratio);
      g.ratio_max = std::max(g.ratio_max, ratio);
      // The band holds [0.77, 1.3] whatever the edf: its quantiles only matter outside that.
      if (ratio < 0.77 || ratio > 1.3) {
        const auto [low, high] = ratio_band(t.edf);
        if (ratio < low || ratio > high) ++g.ratio_outside;
      }
    }
    const bool in_band = fit_avar[i] >= t.avar_low && fit_avar[i] <= t.avar_high;
    if (in_band || std::fabs(ratio - 1) <= 0.05) ++g.within;
  }
  if (!(g.ratio_max > 0)) g.ratio_min = g.ratio_max = 0;
  // 80 %: neighbouring taus err together, so a right model's share inside the 95 % intervals
  // falls under 90 % on about one white-noise record in twenty-five.
  g.fits = g.taus > 0 && g.within_fraction() >= 0.8 && g.ratio_outside == 0;
  return g;
}

const char* model_kind_name(ModelKind kind) { return kind == ModelKind::Textbook ? "textbook" : "extended"; }

Model textbook_model(const FitResult& fit) {
  Model model;
  const TermKind kinds[kNoiseTerms] = {TermKind::Quantization, TermKind::White, TermKind::BiasInstability,
                                       TermKind::RandomWalk, TermKind::RateRamp};
  for (std::size_t j = 0; j < kNoiseTerms; ++j) {
    if (fit.model.value[j] > 0) model.terms.push_back({kinds[j], {fit.model.value[j], 0}});
  }
  return model;
}

ModelFit fit_model(const std::vector<TauEstimate>& taus, double tau0_s, const ModelFitOptions& options) {
  const Problem problem = make_problem(taus, tau0_s, options);
  if (problem.used.empty()) return {};
  return finish_fit(problem, select_model(problem, options), taus, tau0_s, options);
}

ModelFit fit_structure(const std::vector<TauEstimate>& taus, double tau0_s, const Model& structure,
                       const ModelFitOptions& options) {
  ModelFitOptions with_rounding = options;
  Layout layout;
  layout.filter = std::max(1U, structure.filter_samples);
  std::vector<double> start;
  for (const Term& term : structure.terms) {
    if (term.kind == TermKind::Rounding) {
      with_rounding.rounding_lsb = term.value[0];
      continue;
    }
    layout.kinds.push_back(term.kind);
    for (std::size_t p = 0; p < term_info(term.kind).parameters; ++p) start.push_back(std::log(std::max(term.value[p], 1e-300)));
  }
  const Problem problem = make_problem(taus, tau0_s, with_rounding);
  if (problem.used.empty() || layout.kinds.empty()) return {};
  const Eigen::VectorXd theta = Eigen::Map<const Eigen::VectorXd>(start.data(), static_cast<Eigen::Index>(start.size()));
  return finish_fit(problem, levenberg_marquardt(problem, layout, theta), taus, tau0_s, with_rounding);
}

ModelFit textbook_fit(const FitResult& fit, double tau0_s, double rounding_lsb) {
  ModelFit out;
  out.kind = ModelKind::Textbook;
  out.valid = !fit.taus.empty();
  const TermKind kinds[kNoiseTerms] = {TermKind::Quantization, TermKind::White, TermKind::BiasInstability,
                                       TermKind::RandomWalk, TermKind::RateRamp};
  for (std::size_t j = 0; j < kNoiseTerms; ++j) {
    const ParameterEstimate& p = fit.parameters[j];
    if (!(p.high > 0) && !(fit.model.value[j] > 0)) continue;  // a term the fit had switched off
    TermEstimate e;
    e.term = {kinds[j], {fit.model.value[j], 0}};
    e.interval[0] = p;
    out.terms.push_back(e);
    if (fit.model.value[j] > 0) out.model.terms.push_back(e.term);
  }
  (void)rounding_lsb;  // the textbook terms already absorb the record's rounding
  out.structure = "textbook: " + out.model.describe();
  attach_curve(out, fit.taus, tau0_s);
  out.goodness = goodness_of_fit(fit.taus, out.fit_avar);
  out.goodness.chi_squared = fit.chi_squared;
  return out;
}

ModelFit choose_model(const FitResult& textbook, double tau0_s, const ModelFitOptions& options) {
  ModelFit simple = textbook_fit(textbook, tau0_s, options.rounding_lsb);
  // The textbook terms stay when the measurement's own intervals cover their curve at most
  // taus (80 %: a right model covers about 95 %, and neighbouring taus err together).
  if (simple.goodness.within_fraction() >= options.textbook_coverage) return simple;
  ModelFit extended = fit_model(textbook.taus, tau0_s, options);
  if (!extended.valid) return simple;
  return extended.goodness.within_fraction() >= simple.goodness.within_fraction() ? extended : simple;
}

}  // namespace vimu::host::allan
