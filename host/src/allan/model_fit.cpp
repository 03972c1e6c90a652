#include "vimu/host/allan/model_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <utility>

#include <Eigen/Dense>

#include "model_fit_problem.hpp"
#include "vimu/host/allan/chi_squared.hpp"

namespace vimu::host::allan {
namespace {

using namespace model_fit_detail;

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
    for (std::size_t p = 0; p < term_info(kind).parameters; ++p)
      theta(k + static_cast<Eigen::Index>(p)) = std::clamp(theta(k + static_cast<Eigen::Index>(p)), -200.0, 50.0);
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
        row(i) =
            term_avar(shifted, (*problem.taus)[problem.used[static_cast<std::size_t>(i)]].cluster_size, problem.tau0, model.filter_samples);
      }
      jacobian.col(k - first_free) = (table_residuals(problem, table, static_cast<Eigen::Index>(t), &row) - r) / kStep;
    }
  }
  return jacobian;
}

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
      case TermKind::BiasInstability:
        start[0] = std::sqrt(largest / 0.44);
        break;
      case TermKind::RateRamp:
        start[0] = std::sqrt(2 * last.avar * 0.1) / last.tau_s;
        break;
      case TermKind::RandomWalk:
        start[0] = std::sqrt(3 * last.avar * 0.1 / last.tau_s);
        break;
      default:
        start[0] = std::sqrt(largest) * problem.tau0;
        break;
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
  for (std::size_t j = 0; j < kNoiseTerms; ++j) {
    if (fit.model.value[j] > 0) model.terms.push_back({kTextbookTerms[j], {fit.model.value[j], 0}});
  }
  return model;
}

ModelFit fit_model(const std::vector<TauEstimate>& taus, double tau0_s, const ModelFitOptions& options) {
  const Problem problem = make_problem(taus, tau0_s, options);
  if (problem.used.empty()) return {};
  return finish_fit(problem, select_model(problem, options), taus, tau0_s, options);
}

ModelFit fit_structure(const std::vector<TauEstimate>& taus, double tau0_s, const Model& structure, const ModelFitOptions& options) {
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
  for (std::size_t j = 0; j < kNoiseTerms; ++j) {
    const ParameterEstimate& p = fit.parameters[j];
    if (!(p.high > 0) && !(fit.model.value[j] > 0)) continue;  // a term the fit had switched off
    TermEstimate e;
    e.term = {kTextbookTerms[j], {fit.model.value[j], 0}};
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
