#pragma once
// The weighted least-squares problem of the Allan model fit, shared by the search
// (model_fit.cpp) and the intervals (model_intervals.cpp), made here. Internal to vimu_host.
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "vimu/host/allan/model_fit.hpp"

namespace vimu::host::allan::model_fit_detail {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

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

struct Solution {
  Layout layout;
  Eigen::VectorXd theta;
  double cost = kInfinity;  // sum of squared weighted residuals
  double aic() const { return cost + 2.0 * static_cast<double>(theta.size()); }
};

// The model of a layout's parameters (log values), with the rounding term last when given.
Model to_model(const Layout& layout, const Eigen::VectorXd& theta, double rounding_lsb);

// The weighted problem over the taus with enough degrees of freedom (empty `used`: too few).
Problem make_problem(const std::vector<TauEstimate>& taus, double tau0_s, const ModelFitOptions& options);

// Intervals of every fitted parameter, and the goodness of fit they come with: the sandwich
// covariance of the fit (model_intervals.cpp). Cost: a few model evaluations per parameter and
// one taus x taus correlation matrix.
std::vector<TermEstimate> intervals(const Problem& problem, const Solution& solution, double confidence, GoodnessOfFit& goodness);

}  // namespace vimu::host::allan::model_fit_detail
