#pragma once
// A noise model that follows the data: the textbook terms plus Gauss-Markov processes,
// sinusoids and the sensor's output filter (noise_terms.hpp), chosen and fitted jointly to
// the Allan variances at every estimated tau.
//
// Fit: weighted nonlinear least squares (Levenberg-Marquardt, parameters in log space) of
// log AVAR, each tau weighted by 1 / (var_stat + floor^2): var_stat = 2 / edf is the
// estimate's own variance, the floor (2 %) the model error a real sensor always has, so that
// the huge EDF of the shortest taus does not let them decide alone (GMWM weighs by the
// estimates' variances in the same way; Guerrier et al. 2013).
// Selection: forward steps from N + Q + K (each output filter length 1..4): the term whose
// addition lowers AIC = sum r^2 + 2 k most (a Gauss-Markov process, a sinusoid, flicker,
// rate ramp, K, Q), while AIC drops by more than 10; then backward steps that drop a term the
// fit does not need. Intervals: the linearized covariance at one tau per octave (neighbours
// at denser taus are nearly the same numbers), each tau weighted by its own variance plus
// the model error the residuals ask for (the relative error that makes chi2 equal its
// degrees of freedom; 0 when the model fits), so that misfit widens them.
#include <cstdint>
#include <string>
#include <vector>

#include "vimu/host/allan/noise_fit.hpp"
#include "vimu/host/allan/noise_terms.hpp"

namespace vimu::host::allan {

struct TermEstimate {
  Term term;                                                     // the fitted values
  std::array<ParameterEstimate, kMaxTermParameters> interval{};  // per parameter (estimate, 95 % low/high, identified)
};

struct GoodnessOfFit {
  std::size_t taus = 0;                 // taus judged (edf >= 2)
  std::size_t within = 0;               // of those: fit inside the measured 95 % interval, or within 5 %
  double ratio_min = 0, ratio_max = 0;  // fit ADEV / measured ADEV where edf >= 10
  std::size_t ratio_outside = 0;        // of those: the ratio outside [0.77, 1.3] and the 99.9 % interval
  double chi_squared = 0;               // log AVAR residuals over their own variances, one tau per octave
  std::size_t dof = 0;
  double model_error = 0;  // relative AVAR error beyond the statistics that makes chi2 = dof
  bool fits = false;       // within >= 80 % and no ratio outside its band
  double within_fraction() const { return taus == 0 ? 0.0 : static_cast<double>(within) / static_cast<double>(taus); }
};

struct ModelFitOptions {
  double model_error_floor = 0.02;
  double statistical_cap = 0.1;  // the long taus' variance counts at most as 10 % (see the weights)
  unsigned max_gauss_markov = 3;
  unsigned max_sinusoids = 2;
  unsigned max_oscillations = 2;  // narrow-band noise (a vibration mode of finite width)
  unsigned max_filter_samples = 4;
  double aic_step = 10;            // a term must lower AIC by this much
  double rounding_lsb = 0;         // the record's LSB (a known rounding term), 0: none
  double textbook_coverage = 0.8;  // choose_model keeps the textbook fit when it covers this share of taus
  double confidence = 0.95;
  // Only terms with a finite state-space form (no flicker floor, no rate ramp): what an
  // emulator can reproduce (a digital twin's profile).
  bool finite_state_only = false;
};

enum class ModelKind : std::uint8_t { Textbook, Extended };
const char* model_kind_name(ModelKind kind);

struct ModelFit {
  bool valid = false;
  ModelKind kind = ModelKind::Extended;
  Model model;
  std::vector<TermEstimate> terms;                 // the fitted terms (the rounding term, if any, last)
  std::vector<double> fit_avar;                    // at each input tau
  std::vector<std::vector<double>> contributions;  // [term][tau]
  GoodnessOfFit goodness;
  double aic = 0;
  std::string structure;  // model.describe()
};

// `taus` as from fit_noise_model (measured AVAR, EDF and intervals).
ModelFit fit_model(const std::vector<TauEstimate>& taus, double tau0_s, const ModelFitOptions& options = {});

// The terms of `structure` (kinds, filter, rounding) fitted to `taus` from its values as the
// start, with intervals as fit_model's: how well a known model's parameters are recovered.
ModelFit fit_structure(const std::vector<TauEstimate>& taus, double tau0_s, const Model& structure, const ModelFitOptions& options = {});

// The goodness of any fitted AVAR curve against the measurement.
GoodnessOfFit goodness_of_fit(const std::vector<TauEstimate>& taus, const std::vector<double>& fit_avar);

// The textbook fit as a Model (Q N B K R with their values; zero terms left out).
Model textbook_model(const FitResult& fit);
// The textbook fit as a ModelFit: its terms with the GLS intervals (unidentified ones too,
// so that reports can give their bounds), its curve and its goodness of fit.
ModelFit textbook_fit(const FitResult& fit, double tau0_s, double rounding_lsb = 0);

// The model to report: the textbook fit when the measured intervals cover its curve at most
// taus (so data that follow the five terms keep their calibrated GLS intervals), else the
// extended fit (else the textbook one anyway, said not to fit).
ModelFit choose_model(const FitResult& textbook, double tau0_s, const ModelFitOptions& options = {});

}  // namespace vimu::host::allan
