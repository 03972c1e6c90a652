// The VIO configs' noise values from a record's reported models (noise_report.hpp's vio_noise).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "vimu/host/analysis/noise_report.hpp"

namespace vimu::host::analysis {
namespace {

bool si_unit(const std::string& unit) { return unit == "rad/s" || unit == "m/s^2"; }

using allan::kRandomWalk;
using allan::TermKind;

// Which of the model's terms a VIO config counts as bias (slow) and which as noise (fast):
// Gauss-Markov processes with T >= 1 s and sinusoids and oscillations below 1 Hz are bias,
// faster ones noise.
bool is_bias(const allan::Term& term) {
  switch (term.kind) {
    case TermKind::RandomWalk:
    case TermKind::BiasInstability:
    case TermKind::RateRamp:
      return true;
    case TermKind::GaussMarkov:
      return term.value[1] >= 1.0;
    case TermKind::Sinusoid:
    case TermKind::Oscillation:
      return term.value[1] < 1.0;
    default:
      return false;
  }
}

// A fast term's share of the noise density (squared): per sample it adds its variance, over
// long times (Gauss-Markov) its low-frequency density; the larger counts.
double noise_density_squared(const allan::Term& term, double tau0) {
  switch (term.kind) {
    case TermKind::GaussMarkov:
      return std::max(term.value[0] * term.value[0] * tau0, 2 * term.value[0] * term.value[0] * term.value[1]);
    case TermKind::Sinusoid:
      return term.value[0] * term.value[0] * tau0 / 2;
    case TermKind::Oscillation: {  // its variance per sample, or its density at 0 Hz
      const double s2 = term.value[0] * term.value[0], turn = 2 * 3.14159265358979323846 * term.value[1] * term.value[2];
      return std::max(s2 * tau0, 2 * s2 * term.value[2] / (1 + turn * turn));
    }
    case TermKind::Rounding:
      return term.value[0] * term.value[0] * tau0 / 12;
    default:
      return 0;
  }
}

// The slow terms a single random walk does not hold (all but K), as text.
std::string other_bias_terms(const ChannelReport& r, const std::string& unit) {
  std::string text;
  for (const auto& e : r.model.terms) {
    if (!is_bias(e.term) || e.term.kind == TermKind::RandomWalk) continue;
    const allan::ParameterEstimate& p = e.interval[0];
    const std::string u = parameter_unit(e.term.kind, 0, unit);
    const std::string value =
        p.identified ? fmt::format("{:.4g} {}", p.estimate, u) : fmt::format("< {:.3g} {} (not identified)", p.high, u);
    switch (e.term.kind) {
      case TermKind::BiasInstability:
        text += "; bias instability B " + value;
        break;
      case TermKind::RateRamp:
        text += "; rate ramp R " + value;
        break;
      case TermKind::GaussMarkov:
        text += fmt::format("; Gauss-Markov sigma {}, tau {:.3g} s", value, e.term.value[1]);
        break;
      case TermKind::Sinusoid:
        text += fmt::format("; sinusoid {} at {:.3g} Hz", value, e.term.value[1]);
        break;
      case TermKind::Oscillation:
        text += fmt::format("; oscillation {} at {:.3g} Hz", value, e.term.value[1]);
        break;
      default:
        text += fmt::format("; {} {}", allan::term_info(e.term.kind).name, value);
        break;
    }
  }
  return text;
}

// The random walk that covers the model's slow terms over 1 s .. horizon, and whether every one
// of them is identified.
std::pair<double, bool> covering_walk(const ChannelReport& r, double tau0, double horizon_s) {
  double largest = 0;
  for (const auto& t : r.fit.taus) {
    if (t.tau_s < 1 || t.tau_s > horizon_s) continue;
    double bias = 0;
    for (const auto& term : r.model.model.terms) {
      if (is_bias(term)) bias += allan::term_avar(term, t.cluster_size, tau0, r.model.model.filter_samples);
    }
    largest = std::max(largest, 3 * bias / t.tau_s);
  }
  bool identified = true;
  for (const auto& e : r.model.terms) {
    if (is_bias(e.term)) identified = identified && e.interval[0].identified;
  }
  return {std::sqrt(largest), identified};
}

// The fitted K: the reported model's; where the model has no K, a bound on K alone: the
// largest K whose AVAR (K^2 tau / 3) stays under the measured AVAR's 95 % upper limit at every
// tau (the tightest tau said as `where`).
allan::ParameterEstimate fitted_walk(const ChannelReport& r, double* where_tau_s = nullptr) {
  for (const auto& e : r.model.terms) {
    if (e.term.kind == TermKind::RandomWalk) return e.interval[0];
  }
  allan::ParameterEstimate bound;
  bound.high = std::numeric_limits<double>::infinity();
  for (const auto& t : r.fit.taus) {
    if (t.edf < 2 || !(t.avar_high > 0)) continue;
    const double k = std::sqrt(3 * t.avar_high / t.tau_s);
    if (k < bound.high) {
      bound.high = k;
      if (where_tau_s != nullptr) *where_tau_s = t.tau_s;
    }
  }
  return bound;
}

VioValue walk_value(const ChannelReport& r, double tau0, const VioOptions& options) {
  const auto [cover, cover_identified] = covering_walk(r, tau0, options.horizon_s);
  const std::string unit = r.channel.is_gyro ? "rad/s" : "m/s^2";
  if (options.covering_walk) {
    if (cover > 0 && cover_identified) return {cover, true, fmt::format("covers the model's bias terms over 1-{:g} s", options.horizon_s)};
    const double bound = std::max(cover, r.fit.parameters[kRandomWalk].high);
    if (bound > 0) return {bound, false, "95 % upper bound: bias terms not identified (a longer record would identify them)"};
    return {};
  }
  double where_tau_s = 0;
  const allan::ParameterEstimate k = fitted_walk(r, &where_tau_s);
  std::string beside = other_bias_terms(r, unit);
  if (!beside.empty() && cover > 0) {
    beside += fmt::format("; a random walk covering them all over 1-{:g} s: {:.3g} (--vio-walk covering)", options.horizon_s, cover);
  }
  if (k.identified) return {k.estimate, true, fmt::format("fitted K [{:.4g}, {:.4g}]{}", k.low, k.high, beside)};
  if (where_tau_s > 0 && std::isfinite(k.high)) {
    return {k.high, false,
            fmt::format("95 % upper bound: K is not in the model (K^2 tau / 3 under the measured AVAR's upper limit, tightest at "
                        "tau {:.3g} s){}",
                        where_tau_s, beside)};
  }
  if (k.high > 0 && std::isfinite(k.high)) return {k.high, false, "95 % upper bound: K not identified" + beside};
  return {};
}

VioValue density_value(const ChannelReport& r, double tau0, const VioOptions& options) {
  double fast = 0;
  bool fast_identified = true;
  for (const auto& e : r.model.terms) {
    const double share = is_bias(e.term) ? 0 : noise_density_squared(e.term, tau0);
    if (!(share > 0)) continue;  // white itself, slow terms, quantization (it only shapes the first taus)
    fast += share;
    fast_identified = fast_identified && e.interval[0].identified;
  }
  if (r.motion.white_source == NoiseSource::Differences) {
    const auto& d = r.motion.differences.white;
    return {d.estimate, true, "white noise from the 2nd/3rd differences (the sensor moved; the full fit had too little still data)"};
  }
  const allan::ParameterEstimate* white = model_white(r);
  if (white == nullptr || !(white->identified || white->high > 0)) return {};
  const double n = white->identified ? white->estimate : white->high;
  const std::string what = white->identified ? fmt::format("white noise N [{:.4g}, {:.4g}]", white->low, white->high)
                                             : "95 % upper bound: white noise not identified";
  if (!(fast > 0)) return {n, white->identified, what};
  const double with_fast = std::sqrt(n * n + fast);
  if (options.density_with_fast_terms) {
    return {with_fast, white->identified && fast_identified,
            what + " with the fast terms (rounding, Gauss-Markov under 1 s, sinusoids and oscillations from 1 Hz)"};
  }
  return {n, white->identified,
          what + fmt::format("; with the fast terms (rounding, Gauss-Markov under 1 s, sinusoids from 1 Hz) {:.3g} (--vio-noise with-fast)",
                             with_fast)};
}

// The largest axis; a bound if any axis's value is one.
VioValue combine(const std::vector<VioValue>& values, const std::string& what) {
  // The largest identified axis: an identified number is given as such, not buried under
  // another axis's bound (that bound is said beside it); only bounds: the largest of them.
  const VioValue* top = nullptr;
  const VioValue* top_bound = nullptr;
  for (const VioValue& v : values) {
    if (!(v.value > 0)) continue;
    const VioValue*& slot = v.identified ? top : top_bound;
    if (slot == nullptr || v.value > slot->value) slot = &v;
  }
  if (top == nullptr && top_bound == nullptr)
    throw std::runtime_error("no value for " + what + ": no analysed axis identifies or bounds it");
  if (top == nullptr) return *top_bound;
  VioValue out = *top;
  if (top_bound != nullptr && top_bound->value > top->value) {
    out.note += fmt::format("; another axis bounds it only, < {:.3g}", top_bound->value);
  }
  return out;
}

}  // namespace

VioNoise vio_noise(const std::vector<ChannelReport>& reports, double rate_hz, const VioOptions& options) {
  VioNoise n;
  n.rate_hz = rate_hz;
  n.options = options;
  std::vector<VioValue> gyro_density, gyro_walk, accel_density, accel_walk;
  for (const ChannelReport& r : reports) {
    if (!si_unit(r.channel.unit) || !r.channel.not_analysed.empty()) continue;
    n.axes.push_back({r.channel.name, density_value(r, 1.0 / rate_hz, options), walk_value(r, 1.0 / rate_hz, options)});
    (r.channel.is_gyro ? gyro_density : accel_density).push_back(n.axes.back().noise_density);
    (r.channel.is_gyro ? gyro_walk : accel_walk).push_back(n.axes.back().random_walk);
  }
  n.gyro_noise_density = combine(gyro_density, "the gyroscope noise density");
  n.gyro_random_walk = combine(gyro_walk, "the gyroscope random walk");
  n.accel_noise_density = combine(accel_density, "the accelerometer noise density");
  n.accel_random_walk = combine(accel_walk, "the accelerometer random walk");
  return n;
}

}  // namespace vimu::host::analysis
