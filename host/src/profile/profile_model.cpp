#include "vimu/host/profile/profile_model.hpp"

#include <stdexcept>
#include <utility>

#include <fmt/core.h>

#include "vimu/protocol/error_terms.hpp"

namespace vimu::host::profile {

using protocol::AxisTerm;
using protocol::profile_key;
namespace {

using allan::Term;
using allan::TermEstimate;
using allan::TermKind;

// "identified [low, high]" or "not identified (95 % upper bound high): the fit's value".
std::string describe(const allan::ParameterEstimate& p) {
  if (p.identified) return fmt::format("[{:.4g}, {:.4g}]", p.low, p.high);
  return fmt::format("NOT IDENTIFIED (95 % upper bound {:.4g}): the fit's value, which reproduces the measured curve", p.high);
}

// A term below 1e-6 of the fitted AVAR at every tau (a fit's leftover, e.g. Q = 2e-14 m/s
// beside N = 3e-3): left out of the profile, where it could be below the firmware's
// resolution and changes nothing.
bool invisible(const allan::ModelFit& fit, std::size_t term) {
  if (term >= fit.contributions.size()) return false;
  for (std::size_t i = 0; i < fit.contributions[term].size() && i < fit.fit_avar.size(); ++i) {
    if (fit.contributions[term][i] > 1e-6 * fit.fit_avar[i]) return false;
  }
  return true;
}

}  // namespace

allan::Model allan_model(const ProfileAxis& axis, double output_lsb) {
  allan::Model model;
  model.filter_samples = axis.output_filter_samples;
  for (const auto& [term, kind] :
       {std::pair{AxisTerm::QuantizationNoise, TermKind::Quantization}, std::pair{AxisTerm::WhiteNoise, TermKind::White},
        std::pair{AxisTerm::BiasRandomWalk, TermKind::RandomWalk}}) {
    if (axis.value(term) > 0) model.terms.push_back({kind, {axis.value(term), 0}});
  }
  for (const auto& term : axis.gauss_markov) {
    if (term.sigma > 0) model.terms.push_back({TermKind::GaussMarkov, {term.sigma, term.time_s}});
  }
  for (const auto& term : axis.sinusoids) {
    if (term.amplitude > 0) model.terms.push_back({TermKind::Sinusoid, {term.amplitude, term.frequency_hz}});
  }
  for (const auto& term : axis.oscillations) {
    if (term.sigma > 0) model.terms.push_back({TermKind::Oscillation, {term.sigma, term.frequency_hz, term.time_s}});
  }
  if (output_lsb > 0) model.terms.push_back({TermKind::Rounding, {output_lsb, 0}});
  return model;
}

ProfileAxis profile_axis(const allan::ModelFit& fit) {
  ProfileAxis axis;
  axis.output_filter_samples = fit.model.filter_samples;
  for (std::size_t t = 0; t < fit.terms.size(); ++t) {
    const TermEstimate& estimate = fit.terms[t];
    const Term& term = estimate.term;
    if (invisible(fit, t)) continue;
    switch (term.kind) {
      case TermKind::Quantization:
        axis.value(AxisTerm::QuantizationNoise) = term.value[0];
        axis.comments[profile_key(AxisTerm::QuantizationNoise)] = describe(estimate.interval[0]);
        break;
      case TermKind::White:
        axis.value(AxisTerm::WhiteNoise) = term.value[0];
        axis.comments[profile_key(AxisTerm::WhiteNoise)] = describe(estimate.interval[0]);
        break;
      case TermKind::RandomWalk:
        axis.value(AxisTerm::BiasRandomWalk) = term.value[0];
        axis.comments[profile_key(AxisTerm::BiasRandomWalk)] = describe(estimate.interval[0]);
        break;
      case TermKind::GaussMarkov:
        axis.gauss_markov.push_back({term.value[0], term.value[1]});
        axis.comments[fmt::format("{}[{}]", profile_key(AxisTerm::GaussMarkov), axis.gauss_markov.size() - 1)] =
            fmt::format("sigma {}; time_s {}", describe(estimate.interval[0]), describe(estimate.interval[1]));
        break;
      case TermKind::Sinusoid:
        axis.sinusoids.push_back({term.value[0], term.value[1]});
        axis.comments[fmt::format("{}[{}]", profile_key(AxisTerm::Sinusoids), axis.sinusoids.size() - 1)] =
            fmt::format("amplitude {}; frequency {}", describe(estimate.interval[0]), describe(estimate.interval[1]));
        break;
      case TermKind::Oscillation:
        axis.oscillations.push_back({term.value[0], term.value[1], term.value[2]});
        axis.comments[fmt::format("{}[{}]", profile_key(AxisTerm::Oscillations), axis.oscillations.size() - 1)] =
            fmt::format("sigma {}; frequency {}; time_s {}", describe(estimate.interval[0]), describe(estimate.interval[1]),
                        describe(estimate.interval[2]));
        break;
      case TermKind::Rounding:
        break;  // the sensor's output_lsb
      case TermKind::BiasInstability:
      case TermKind::RateRamp:
        throw std::runtime_error(std::string("a device profile cannot hold ") + allan::term_info(term.kind).name +
                                 " (no finite-state form); fit without it");
    }
  }
  if (axis.comments.count(profile_key(AxisTerm::WhiteNoise)) == 0)
    axis.comments[profile_key(AxisTerm::WhiteNoise)] = "not in the fitted model";
  return axis;
}

}  // namespace vimu::host::profile
