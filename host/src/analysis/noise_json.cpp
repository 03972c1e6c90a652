// vimu allan's JSON (docs/allan-result.schema.json): every number with its unit, and every
// fitted one with its status: identified (estimate, 95 % interval), bound (not identified: its
// 95 % upper bound), not_identified (no bound), rejected (a model the report rejects: its
// numbers as they came out, never identified). `parameters` is the model the report gives as
// the answer; a textbook fit the report set aside is `rejected_textbook_fit`.
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vimu/host/analysis/noise_report.hpp"

namespace vimu::host::analysis {
namespace {

using allan::kWhite;
using allan::TermKind;
using nlohmann::json;

json number_or_null(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

const char* status_of(const allan::ParameterEstimate& p, bool rejected) {
  if (rejected) return "rejected";
  if (p.identified) return "identified";
  return p.high > 0 && std::isfinite(p.high) ? "bound" : "not_identified";
}

// Unidentified: no estimate, the 95 % upper bound as `high`. Rejected: as the fit gave them.
json parameter_json(const allan::ParameterEstimate& p, const std::string& unit, bool rejected = false) {
  const bool shown = p.identified || rejected;
  return {{"estimate", shown ? number_or_null(p.estimate) : json(nullptr)},
          {"low", shown ? number_or_null(p.low) : json(nullptr)},
          {"high", p.high > 0 ? number_or_null(p.high) : json(nullptr)},
          {"identified", p.identified && !rejected},
          {"status", status_of(p, rejected)},
          {"unit", unit}};
}

// A term's parameters: one object per parameter (a one-parameter term: that object itself).
json term_parameters(const allan::TermEstimate& e, const std::string& unit, bool rejected, bool flat) {
  const allan::TermInfo& info = allan::term_info(e.term.kind);
  if (flat && info.parameters == 1) return parameter_json(e.interval[0], parameter_unit(e.term.kind, 0, unit), rejected);
  json parameters = json::object();
  for (std::size_t p = 0; p < info.parameters; ++p) {
    parameters[info.parameter_names[p]] = parameter_json(e.interval[p], parameter_unit(e.term.kind, p, unit), rejected);
  }
  return parameters;
}

// The term's key among the model's: numbered where a kind can repeat (gauss_markov_1, ...).
std::string term_key(TermKind kind, std::vector<int>& seen) {
  const allan::TermInfo& info = allan::term_info(kind);
  const int index = ++seen[static_cast<std::size_t>(info.kind)];
  const bool numbered = kind == TermKind::GaussMarkov || kind == TermKind::Sinusoid || kind == TermKind::Oscillation;
  std::string key(info.name);
  if (numbered) key.append(1, '_').append(std::to_string(index));
  return key;
}

json goodness_json(const allan::GoodnessOfFit& g) {
  return {{"taus", g.taus},
          {"within", g.within},
          {"within_fraction", g.within_fraction()},
          {"ratio_min", g.ratio_min},
          {"ratio_max", g.ratio_max},
          {"chi_squared", g.chi_squared},
          {"dof", g.dof},
          {"model_error", g.model_error},
          {"ratio_outside", g.ratio_outside},
          {"fits", g.fits},
          {"rule",
           "fits: the fitted ADEV inside the measured 95 % interval or within 5 % at >= 80 % of the taus with edf >= 2, "
           "and fit / measured within [0.77, 1.3] or the measured 99.9 % interval at every tau with edf >= 10"}};
}

json model_json(const allan::ModelFit& m, const std::string& unit) {
  const bool rejected = !m.goodness.fits;
  json terms = json::array();
  for (const allan::TermEstimate& e : m.terms) {
    terms.push_back({{"term", allan::term_info(e.term.kind).name}, {"parameters", term_parameters(e, unit, rejected, false)}});
  }
  // Each term's share of the curve, as the Allan deviation it alone would give.
  json contributions = json::object();
  std::vector<int> seen(allan::kTermKinds, 0);
  for (std::size_t t = 0; t < m.model.terms.size() && t < m.contributions.size(); ++t) {
    json adev = json::array();
    for (double avar : m.contributions[t]) adev.push_back(std::sqrt(avar));
    contributions[term_key(m.model.terms[t].kind, seen)] = adev;
  }
  json fit_adev = json::array();
  for (double avar : m.fit_avar) fit_adev.push_back(std::sqrt(avar));
  return {{"kind", allan::model_kind_name(m.kind)},   {"structure", m.structure}, {"filter_samples", m.model.filter_samples},
          {"status", rejected ? "rejected" : "fits"}, {"terms", terms},           {"fit_adev", fit_adev},
          {"contributions", contributions},           {"adev_unit", unit},        {"goodness", goodness_json(m.goodness)}};
}

json motion_json(const MotionReport& m, const std::string& unit) {
  return {{"mode", m.mode},
          {"still_s", m.still_s},
          {"moving_s", m.moving_s},
          {"still_runs", m.still_runs},
          {"outside_reference", m.outside_reference},
          {"full_fit", m.full_fit},
          {"white_source", motion::noise_source_label(m.white_source)},
          {"differences",
           {{"white_noise", parameter_json(m.differences.white, parameter_unit(TermKind::White, 0, unit))},
            {"quantization", parameter_json(m.differences.quantization, parameter_unit(TermKind::Quantization, 0, unit))},
            {"white_near_nyquist", m.differences.white_near_nyquist},
            {"terms", m.differences.terms}}}};
}

// The textbook fit's Q N B K R with their extras.
json textbook_json(const ChannelReport& r, bool rejected) {
  json parameters = json::object();
  for (std::size_t t = 0; t < allan::kNoiseTerms; ++t) {
    parameters[allan::noise_term_name(t)] =
        parameter_json(r.fit.parameters[t], parameter_unit(allan::kTextbookTerms[t], 0, r.channel.unit), rejected);
  }
  return {{"parameters", parameters},
          {"random_walk_method", allan::random_walk_method_name(r.fit.random_walk_method)},
          {"random_walk_variance_domain",
           parameter_json(r.fit.random_walk_variance_domain, parameter_unit(TermKind::RandomWalk, 0, r.channel.unit), rejected)}};
}

// The reported model's terms, keyed as textbook_json keys Q N B K R (and numbered repeats).
json reported_parameters(const ChannelReport& r) {
  const bool rejected = !r.model.goodness.fits;
  json parameters = json::object();
  std::vector<int> seen(allan::kTermKinds, 0);
  for (const allan::TermEstimate& e : r.model.terms) {
    parameters[term_key(e.term.kind, seen)] = term_parameters(e, r.channel.unit, rejected, true);
  }
  return parameters;
}

json channel_json(const io::SeriesInfo& info, const ChannelReport& r) {
  json j = {{"name", r.channel.name},
            {"unit", r.channel.unit},
            {"quantum", r.channel.scale},
            {"lsb", r.channel.lsb > 0 ? json(r.channel.lsb) : json(nullptr)}};
  if (!r.channel.not_analysed.empty()) {
    j["analysed"] = false;
    j["reason"] = r.channel.not_analysed;
    return j;
  }
  j["analysed"] = true;
  j["motion"] = motion_json(r.motion, r.channel.unit);
  const std::string white_unit = parameter_unit(TermKind::White, 0, r.channel.unit);
  const allan::ParameterEstimate white = reported_white(r);
  j["white_noise_reported"] = parameter_json(white, white_unit);  // from motion.white_source
  allan::ParameterEstimate sigma = white;
  for (double* v : {&sigma.estimate, &sigma.low, &sigma.high}) *v *= std::sqrt(info.rate_hz);
  j["discrete_white_sigma"] = parameter_json(sigma, r.channel.unit);  // N sqrt(rate): the per-sample sigma
  if (!r.motion.full_fit) return j;
  json tau = json::array(), adev = json::array(), low = json::array(), high = json::array(), terms = json::array(), edf = json::array();
  for (const auto& t : r.fit.taus) {
    tau.push_back(t.tau_s);
    adev.push_back(std::sqrt(t.avar));
    low.push_back(std::sqrt(t.avar_low));
    high.push_back(std::sqrt(t.avar_high));
    terms.push_back(t.terms);
    edf.push_back(t.edf);
  }
  j.update(json{{"tau_s", tau},
                {"adev", adev},
                {"adev_low", low},
                {"adev_high", high},
                {"terms", terms},
                {"edf", edf},
                {"units",
                 {{"tau_s", "s"},
                  {"adev", r.channel.unit},
                  {"adev_low", r.channel.unit},
                  {"adev_high", r.channel.unit},
                  {"fit_adev", r.channel.unit},
                  {"terms", "differences"},
                  {"edf", "1"}}}});
  const bool textbook_reported = r.model.kind == allan::ModelKind::Textbook;
  j["parameters"] = reported_parameters(r);  // the model the report gives as the answer
  if (textbook_reported) {
    const json textbook = textbook_json(r, !r.model.goodness.fits);
    j["random_walk_method"] = textbook["random_walk_method"];
    j["random_walk_variance_domain"] = textbook["random_walk_variance_domain"];
  } else {
    j["rejected_textbook_fit"] = textbook_json(r, true);
  }
  j["line_method"] = {
      {"white_noise", {{"estimate", r.line.white_noise}, {"unit", white_unit}, {"status", "line_method"}}},
      {"random_walk",
       {{"estimate", r.line.random_walk}, {"unit", parameter_unit(TermKind::RandomWalk, 0, r.channel.unit)}, {"status", "line_method"}}}};
  j["model"] = model_json(r.model, r.channel.unit);
  j["fit_adev"] = j["model"]["fit_adev"];  // beside adev, the chosen model's
  return j;
}

json vio_value_json(const VioValue& v, const std::string& unit) {
  return {{"value", v.value},
          {"identified", v.identified},
          {"status", v.identified ? "identified" : "bound"},
          {"unit", unit},
          {"note", v.note}};
}

json vio_json(const io::SeriesInfo& info, const std::vector<ChannelReport>& reports, const VioOptions& vio) {
  const VioNoise n = vio_noise(reports, info.rate_hz, vio);
  json axes = json::object();
  for (const VioAxis& a : n.axes) {
    const bool gyro = a.channel.rfind("gyro", 0) == 0;
    axes[a.channel] = {{"noise_density", vio_value_json(a.noise_density, gyro ? "rad/s/sqrt(Hz)" : "m/s^2/sqrt(Hz)")},
                       {"random_walk", vio_value_json(a.random_walk, gyro ? "rad/s^2/sqrt(Hz)" : "m/s^3/sqrt(Hz)")}};
  }
  return {{"random_walk_rule", vio.covering_walk ? "covering" : "fitted"},
          {"noise_density_rule", vio.density_with_fast_terms ? "with-fast" : "white"},
          {"horizon_s", vio.horizon_s},
          {"gyroscope_noise_density", vio_value_json(n.gyro_noise_density, "rad/s/sqrt(Hz)")},
          {"gyroscope_random_walk", vio_value_json(n.gyro_random_walk, "rad/s^2/sqrt(Hz)")},
          {"accelerometer_noise_density", vio_value_json(n.accel_noise_density, "m/s^2/sqrt(Hz)")},
          {"accelerometer_random_walk", vio_value_json(n.accel_random_walk, "m/s^3/sqrt(Hz)")},
          {"axes", axes}};
}

}  // namespace

std::string json_report(const io::SeriesInfo& info, const std::vector<ChannelReport>& reports, const StillRuns& runs,
                        const VioOptions& vio) {
  json channels = json::array();
  for (const ChannelReport& r : reports) channels.push_back(channel_json(info, r));
  json out = {{"rate_hz", info.rate_hz}, {"samples", info.samples}, {"segments", info.segments}, {"channels", channels}};
  json listed = json::array();
  for (const auto& [first, last] : runs.listed) listed.push_back({first, last});
  out["still_runs"] = {{"count", runs.count}, {"listed", listed}, {"unit", "ns, first and last sample"}};
  json outliers = json::array();
  for (const io::OutlierReport::Listed& o : info.outliers.listed) {
    outliers.push_back({{"time_ns", o.time_ns},
                        {"seconds", static_cast<double>(o.time_ns - info.first_time_ns) * 1e-9},
                        {"channel", info.channels[o.channel].name},
                        {"sigmas", o.sigmas}});
  }
  out["outliers"] = {{"count", info.outliers.count},
                     {"threshold_sigmas", info.outliers.threshold_sigmas},
                     {"listed", outliers},
                     {"rule",
                      "a sample further than threshold_sigmas from the median of the 7 around it (sigma: its block's "
                      "median absolute difference / 0.954) on a channel; that channel's value replaced by the median in every estimate"}};
  try {
    out["vio"] = vio_json(info, reports, vio);
  } catch (const std::runtime_error& error) {
    out["vio"] = {{"error", error.what()}};  // e.g. a record of one axis, or of other units
  }
  return out.dump(1) + "\n";
}

}  // namespace vimu::host::analysis
