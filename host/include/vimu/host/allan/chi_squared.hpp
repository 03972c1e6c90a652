#pragma once
// Chi-squared distribution for real degrees of freedom (confidence intervals of variances).
namespace vimu::host::allan {

// Regularized lower incomplete gamma function P(a, x).
double regularized_gamma_p(double a, double x);
// The p-quantile of chi-squared with k degrees of freedom (k > 0, 0 < p < 1).
double chi_squared_quantile(double p, double k);

// The unified (Feldman-Cousins 1998) interval for a parameter that cannot be negative, in the
// Gaussian limit: an estimate x ~ N(mu, sigma^2) of mu >= 0, ordered by the likelihood ratio
// against the best mu >= 0. Returns the critical value of t = 2 (cost(mu) - min over mu >= 0
// of cost): mu is inside the interval at `confidence` when t <= this value. It rises from
// chi2(2 confidence - 1, 1) at mu = 0 (2.71 at 95 %: one-sided there) to chi2(confidence, 1)
// (3.84) from mu = z sigma on (two-sided there), so that the interval covers mu at the
// confidence for every mu, and the data alone decide between an upper limit and a two-sided
// interval (the bound of a fixed rule over-covers near mu = 0 and under-identifies).
class UnifiedOrdering {
 public:
  explicit UnifiedOrdering(double confidence);
  double critical_value(double mu_over_sigma) const;

 private:
  double confidence_, one_sided_, two_sided_;  // chi2(2 confidence - 1, 1), chi2(confidence, 1)
};
// The same, for one value (the quantiles computed anew: use the class in loops).
double unified_critical_value(double mu_over_sigma, double confidence);

}  // namespace vimu::host::allan
