#include "vimu/host/analysis/noise_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

namespace vimu::host::analysis {
namespace {

using allan::kBiasInstability;
using allan::kQuantization;
using allan::kRandomWalk;
using allan::kRateRamp;
using allan::kWhite;
using allan::TermKind;
using nlohmann::json;

std::string show(const allan::ParameterEstimate& p) {
  if (p.identified) return fmt::format("{:>12.4g} {:>26}", p.estimate, fmt::format("[{:.4g}, {:.4g}]", p.low, p.high));
  return fmt::format("{:>12} {:>26}", "-", p.high > 0 ? fmt::format("not identified, < {:.3g}", p.high) : "not identified");
}

}  // namespace

// Unit of a term's parameter for a channel measured in `unit` (rad/s, m/s^2 or another).
std::string parameter_unit(TermKind kind, std::size_t parameter, const std::string& unit) {
  const bool gyro = unit == "rad/s";
  const bool accel = unit == "m/s^2";
  switch (kind) {
    case TermKind::Quantization:
      return gyro ? "rad" : accel ? "m/s" : unit + " s";
    case TermKind::White:
      return gyro ? "rad/s/sqrt(Hz)" : accel ? "m/s^2/sqrt(Hz)" : unit + "/sqrt(Hz)";
    case TermKind::RandomWalk:
      return gyro ? "rad/s^2/sqrt(Hz)" : accel ? "m/s^3/sqrt(Hz)" : unit + " sqrt(Hz)";
    case TermKind::RateRamp:
      return gyro ? "rad/s^2" : accel ? "m/s^3" : unit + "/s";
    case TermKind::GaussMarkov:
      return parameter == 0 ? unit : "s";
    case TermKind::Sinusoid:
      return parameter == 0 ? unit : "Hz";
    case TermKind::Oscillation:
      return parameter == 0 ? unit : parameter == 1 ? "Hz" : "s";
    default:
      return unit;
  }
}

const allan::ParameterEstimate* model_white(const ChannelReport& r) {
  if (!r.motion.full_fit) return nullptr;
  for (const auto& e : r.model.terms) {
    if (e.term.kind == TermKind::White) return &e.interval[0];
  }
  return nullptr;
}

void fit_channel(ChannelReport& report, double rate_hz, bool extended) {
  report.line = allan::fixed_slope_line_method(report.fit.taus);
  allan::ModelFitOptions options;
  options.rounding_lsb = report.channel.lsb;
  report.model = extended ? allan::choose_model(report.fit, 1.0 / rate_hz, options)
                          : allan::textbook_fit(report.fit, 1.0 / rate_hz, options.rounding_lsb);
}

allan::ParameterEstimate reported_white(const ChannelReport& r) {
  if (r.motion.white_source == NoiseSource::Differences) return r.motion.differences.white;
  const allan::ParameterEstimate* white = model_white(r);
  if (white != nullptr) return *white;
  allan::ParameterEstimate none;
  none.high = std::numeric_limits<double>::infinity();
  return none;
}

NoiseSource choose_white_source(const ChannelReport& r) {
  const allan::ParameterEstimate* white = model_white(r);
  return motion::choose_white_source(r.motion.mode == "reference", white != nullptr && white->identified, r.motion.still_s,
                                     r.motion.moving_s, r.motion.differences.white.identified);
}

allan::FitOptions fit_options_from_terms(const std::string& terms) {
  allan::FitOptions options;
  if (terms == "all") return options;
  options.enabled = {false, false, false, false, false};
  std::string letters;
  for (allan::TermKind kind : allan::kTextbookTerms) letters += std::string(letters.empty() ? "" : ", ") + allan::term_info(kind).letter;
  for (char c : terms) {
    if (c == ',') continue;
    bool known = false;
    for (std::size_t j = 0; j < allan::kNoiseTerms; ++j) {
      if (allan::term_info(allan::kTextbookTerms[j]).letter != c) continue;
      options.enabled[j] = true;
      known = true;
    }
    if (!known) throw std::invalid_argument(std::string("unknown noise term '") + c + "' (use " + letters + " or all)");
  }
  return options;
}

// The still/moving split and the white noise while moving, before the full fit's terms.
void print_motion(const ChannelReport& r, std::FILE* out) {
  const MotionReport& m = r.motion;
  if (m.mode == "detect") {
    fmt::print(out, "{:<10} still {:.1f} s in {} runs, moving {:.1f} s; the full fit {}\n", r.channel.name, m.still_s, m.still_runs,
               m.moving_s,
               m.full_fit ? "is over the still runs only"
                          : fmt::format("did not run ({} still samples; it needs {})", m.still_samples, kMinimumFitSamples));
  } else if (m.mode == "whole") {
    fmt::print(out, "{:<10} unit {} is not a rate or a force: no still detection (--motion auto), the record is analysed whole\n",
               r.channel.name, r.channel.unit);
  } else if (m.mode == "reference") {
    fmt::print(out, "{:<10} residual against the reference ({:.1f} s{}); the full fit is of the residual\n", r.channel.name,
               m.still_s + m.moving_s,
               m.outside_reference > 0 ? fmt::format(", {} samples outside its time range skipped", m.outside_reference) : "");
  }
  fmt::print(out, "{:<10}   {:<24} {}  {}\n", r.channel.name, "white_noise_moving", show(m.differences.white),
             parameter_unit(TermKind::White, 0, r.channel.unit));
  fmt::print(out, "{:<10}   {:<24} {}  {}\n", r.channel.name, "quantization_moving", show(m.differences.quantization),
             parameter_unit(TermKind::Quantization, 0, r.channel.unit));
  if (!m.differences.white_near_nyquist) {
    fmt::print(out,
               "{:<10}   the differences see less noise near the Nyquist frequency than white noise gives (an output "
               "filter): they cannot give N\n",
               r.channel.name);
  }
  const bool whole = m.mode == "whole" && m.white_source == NoiseSource::FullFit;
  fmt::print(out, "{:<10}   white noise reported from: {}\n", r.channel.name,
             whole ? "the full fit (the whole record)" : motion::noise_source_description(m.white_source));
}

void print_outliers(const io::SeriesInfo& info, std::FILE* out) {
  const io::OutlierReport& o = info.outliers;
  if (o.count == 0) return;
  std::string listed;
  for (std::size_t i = 0; i < o.listed.size() && i < 5; ++i) {
    const io::OutlierReport::Listed& l = o.listed[i];
    listed += fmt::format("{}t = {:.3f} s ({}, {:.0f} sigma)", i == 0 ? "" : ", ",
                          static_cast<double>(l.time_ns - info.first_time_ns) * 1e-9, info.channels[l.channel].name, l.sigmas);
  }
  fmt::print(out,
             "outliers: {} samples further than {:g} sigma from the median of the 7 around them, replaced by that "
             "median in every estimate: {}{}\n",
             o.count, o.threshold_sigmas, listed, o.count > 5 ? " ... (the JSON lists the first 100)" : "");
}

void print_table(const io::SeriesInfo& info, const std::vector<ChannelReport>& reports, std::FILE* table_out) {
  fmt::print(table_out, "{} samples at {:.6g} Hz ({:.1f} s){}\n", info.samples, info.rate_hz,
             static_cast<double>(info.samples) / info.rate_hz, info.segments > 1 ? fmt::format(", {} segments", info.segments) : "");
  print_outliers(info, table_out);
  for (const ChannelReport& r : reports) {
    if (!r.channel.not_analysed.empty()) {
      fmt::print(table_out, "{:<10} not analysed: {}\n", r.channel.name, r.channel.not_analysed);
      continue;
    }
    print_motion(r, table_out);
    if (!r.motion.full_fit) continue;
    const auto& g = r.model.goodness;
    fmt::print(table_out,
               "{:<10} model {} ({}): {}; {:.0f} % of {} taus inside the measured intervals or 5 %, fit / measured "
               "{:.3f}-{:.3f}{}\n",
               r.channel.name, allan::model_kind_name(r.model.kind), r.model.structure, g.fits ? "fits" : "DOES NOT FIT",
               100 * g.within_fraction(), g.taus, g.ratio_min, g.ratio_max,
               g.ratio_outside > 0 ? fmt::format(" ({} taus beyond [0.77, 1.3] and their 99.9 % interval)", g.ratio_outside) : "");
    for (const auto& e : r.model.terms) {
      const allan::TermInfo& term = allan::term_info(e.term.kind);
      for (std::size_t p = 0; p < term.parameters; ++p) {
        const std::string name = term.parameters == 1 ? term.name : std::string(term.name) + "." + term.parameter_names[p];
        fmt::print(table_out, "{:<10}   {:<24} {}  {}\n", r.channel.name, name, show(e.interval[p]),
                   parameter_unit(e.term.kind, p, r.channel.unit));
      }
    }
    const auto& white = r.fit.parameters[kWhite];
    if (r.model.kind == allan::ModelKind::Textbook && white.identified) {
      fmt::print(table_out, "{:<10}   {:<24} {:>12.4g} {:>26}  {} (N sqrt(rate): the discrete-time sigma)\n", r.channel.name,
                 "white_sigma_at_rate", white.estimate * std::sqrt(info.rate_hz), "", r.channel.unit);
    }
    if (r.fit.random_walk_method == allan::RandomWalkMethod::BlockLikelihood && r.model.kind == allan::ModelKind::Textbook) {
      fmt::print(table_out, "{:<10}   {:<24} {}  {} (variance-domain fit)\n", r.channel.name, "random_walk_gls",
                 show(r.fit.random_walk_variance_domain), parameter_unit(TermKind::RandomWalk, 0, r.channel.unit));
    }
    fmt::print(table_out, "{:<10}   {:<24} N {:.4g}, K {:.4g} (kalibr_allan's line method)\n", r.channel.name, "line_method",
               r.line.white_noise, r.line.random_walk);
  }
}

}  // namespace vimu::host::analysis
