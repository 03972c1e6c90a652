#pragma once
// Chi-squared distribution for real degrees of freedom (confidence intervals of variances).
namespace vimu::host::allan {

// Regularized lower incomplete gamma function P(a, x).
double regularized_gamma_p(double a, double x);
// The p-quantile of chi-squared with k degrees of freedom (k > 0, 0 < p < 1).
double chi_squared_quantile(double p, double k);

}  // namespace vimu::host::allan
