#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "model_fit_problem.hpp"

namespace vimu::host::allan::model_fit_detail {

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

}  // namespace vimu::host::allan::model_fit_detail
