#include "allan_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/core.h>
#include <fmt/format.h>

namespace vimu::tools {
namespace {

using host::allan::kBiasInstability;
using host::allan::kQuantization;
using host::allan::kRandomWalk;
using host::allan::kRateRamp;
using host::allan::kWhite;

// Unit of each parameter for a channel measured in `unit` (rad/s or m/s^2 or other).
std::string parameter_unit(std::size_t term, const std::string& unit) {
  const bool gyro = unit == "rad/s";
  const bool accel = unit == "m/s^2";
  switch (term) {
    case kQuantization: return gyro ? "rad" : accel ? "m/s" : unit + " s";
    case kWhite: return gyro ? "rad/s/sqrt(Hz)" : accel ? "m/s^2/sqrt(Hz)" : unit + "/sqrt(Hz)";
    case kBiasInstability: return unit;
    case kRandomWalk: return gyro ? "rad/s^2/sqrt(Hz)" : accel ? "m/s^3/sqrt(Hz)" : unit + " sqrt(Hz)";
    case kRateRamp: return gyro ? "rad/s^2" : accel ? "m/s^3" : unit + "/s";
  }
  return unit;
}

std::string number(double value) { return fmt::format("{:.6g}", value); }

std::string json_parameter(const host::allan::ParameterEstimate& p) {
  return fmt::format("{{\"estimate\": {}, \"low\": {}, \"high\": {}, \"identified\": {}}}", number(p.estimate),
                     number(p.low), number(p.high), p.identified ? "true" : "false");
}

void write_file(const std::string& path, const std::string& text) {
  if (path == "-") {
    fmt::print("{}", text);
    return;
  }
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

// The combined value of a sensor for VIO configs: the largest axis (no axis is then
// modelled as quieter than it is).
double combined(const std::vector<ChannelReport>& reports, bool gyro, std::size_t term) {
  double value = 0;
  for (const ChannelReport& r : reports) {
    if (r.channel.is_gyro == gyro && (r.channel.unit == "rad/s" || r.channel.unit == "m/s^2")) {
      value = std::max(value, r.fit.parameters[term].estimate);
    }
  }
  return value;
}

std::string json_report(const SeriesInfo& info, const std::vector<ChannelReport>& reports) {
  std::string out = fmt::format("{{\n  \"rate_hz\": {},\n  \"samples\": {},\n  \"segments\": {},\n  \"channels\": [\n",
                                number(info.rate_hz), info.samples, info.segments);
  for (std::size_t c = 0; c < reports.size(); ++c) {
    const ChannelReport& r = reports[c];
    std::vector<std::string> tau, adev, low, high, terms, edf;
    for (const auto& t : r.fit.taus) {
      tau.push_back(number(t.tau_s));
      adev.push_back(number(std::sqrt(t.avar)));
      low.push_back(number(std::sqrt(t.avar_low)));
      high.push_back(number(std::sqrt(t.avar_high)));
      terms.push_back(std::to_string(t.terms));
      edf.push_back(number(t.edf));
    }
    std::string parameters;
    for (std::size_t j = 0; j < host::allan::kNoiseTerms; ++j) {
      parameters += fmt::format("{}\"{}\": {}", j == 0 ? "" : ", ", host::allan::noise_term_name(j),
                                json_parameter(r.fit.parameters[j]));
    }
    std::string kalibr;
    if (r.channel.unit == "rad/s" || r.channel.unit == "m/s^2") {
      const std::string prefix = r.channel.is_gyro ? "gyroscope" : "accelerometer";
      kalibr = fmt::format(", \"{}_noise_density\": {}, \"{}_random_walk\": {}", prefix,
                           json_parameter(r.fit.parameters[kWhite]), prefix, json_parameter(r.fit.parameters[kRandomWalk]));
    }
    out += fmt::format(
        "    {{\"name\": \"{}\", \"unit\": \"{}\", \"tau_s\": [{}], \"adev\": [{}], \"adev_low\": [{}], \"adev_high\": [{}], "
        "\"terms\": [{}], \"edf\": [{}], \"parameters\": {{{}}}, \"random_walk_method\": \"{}\", "
        "\"random_walk_variance_domain\": {}, \"discrete_white_sigma\": {}, \"line_method\": "
        "{{\"white_noise\": {}, \"random_walk\": {}}}{}}}{}\n",
        r.channel.name, r.channel.unit, fmt::join(tau, ", "), fmt::join(adev, ", "), fmt::join(low, ", "),
        fmt::join(high, ", "), fmt::join(terms, ", "), fmt::join(edf, ", "), parameters,
        host::allan::random_walk_method_name(r.fit.random_walk_method), json_parameter(r.fit.random_walk_variance_domain),
        number(r.fit.parameters[kWhite].estimate * std::sqrt(info.rate_hz)), number(r.line.white_noise),
        number(r.line.random_walk), kalibr, c + 1 < reports.size() ? "," : "");
  }
  out += "  ]\n}\n";
  return out;
}

}  // namespace

void run_plot_script(const std::string& name, const std::vector<std::string>& arguments) {
  std::string script;
  const char* env = name == "allan_plot.py" ? std::getenv("VIMU_PLOT_SCRIPT") : nullptr;
  if (env != nullptr) script = env;
  for (const std::string& candidate : {std::string(VIMU_DATA_DIR) + "/" + name, std::string(VIMU_SOURCE_DIR) + "/tools/" + name}) {
    if (script.empty() && std::filesystem::exists(candidate)) script = candidate;
  }
  if (script.empty()) throw std::runtime_error(name + " not found" + (name == "allan_plot.py" ? " (set VIMU_PLOT_SCRIPT)" : ""));
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string command = python + " '" + script + "'";
  for (const std::string& argument : arguments) command += " '" + argument + "'";
  if (std::system(command.c_str()) != 0) throw std::runtime_error("plotting failed: " + command);
}

host::allan::FitOptions fit_options_from_terms(const std::string& terms) {
  host::allan::FitOptions options;
  if (terms == "all") return options;
  options.enabled = {false, false, false, false, false};
  for (char c : terms) {
    switch (c) {
      case 'Q': options.enabled[host::allan::kQuantization] = true; break;
      case 'N': options.enabled[host::allan::kWhite] = true; break;
      case 'B': options.enabled[host::allan::kBiasInstability] = true; break;
      case 'K': options.enabled[host::allan::kRandomWalk] = true; break;
      case 'R': options.enabled[host::allan::kRateRamp] = true; break;
      case ',': break;
      default: throw std::invalid_argument(std::string("unknown noise term '") + c + "' (use Q, N, B, K, R or all)");
    }
  }
  return options;
}

void merge_levels(std::vector<host::allan::LevelEstimate>& into, const std::vector<host::allan::LevelEstimate>& from) {
  for (const auto& level : from) {
    auto it = std::find_if(into.begin(), into.end(), [&](const auto& e) { return e.cluster_size == level.cluster_size; });
    if (it == into.end()) {
      into.push_back(level);
      continue;
    }
    auto weighted = [](double a, std::uint64_t na, double b, std::uint64_t nb) {
      return na + nb == 0 ? 0.0 : (a * static_cast<double>(na) + b * static_cast<double>(nb)) / static_cast<double>(na + nb);
    };
    it->avar_overlapping = weighted(it->avar_overlapping, it->terms_overlapping, level.avar_overlapping, level.terms_overlapping);
    it->avar_nonoverlapping =
        weighted(it->avar_nonoverlapping, it->terms_nonoverlapping, level.avar_nonoverlapping, level.terms_nonoverlapping);
    it->terms_overlapping += level.terms_overlapping;
    it->terms_nonoverlapping += level.terms_nonoverlapping;
  }
  std::sort(into.begin(), into.end(), [](const auto& a, const auto& b) { return a.cluster_size < b.cluster_size; });
}

void print_table(const SeriesInfo& info, const std::vector<ChannelReport>& reports, std::FILE* table_out) {
  fmt::print(table_out, "{} samples at {:.6g} Hz ({:.1f} s){}\n", info.samples, info.rate_hz,
             static_cast<double>(info.samples) / info.rate_hz,
             info.segments > 1 ? fmt::format(", {} segments", info.segments) : "");
  fmt::print(table_out, "{:<10} {:<17} {:>12} {:>26}  {:>12}  {}\n", "channel", "parameter", "estimate", "95 % interval",
             "line method", "unit");
  for (const ChannelReport& r : reports) {
    for (std::size_t j = 0; j < host::allan::kNoiseTerms; ++j) {
      const auto& p = r.fit.parameters[j];
      const std::string interval =
          p.identified ? fmt::format("[{:.4g}, {:.4g}]", p.low, p.high) : fmt::format("not identified, < {:.3g}", p.high);
      std::string line;
      if (j == kWhite) line = fmt::format("{:.4g}", r.line.white_noise);
      if (j == kRandomWalk) line = fmt::format("{:.4g}", r.line.random_walk);
      fmt::print(table_out, "{:<10} {:<17} {:>12.4g} {:>26}  {:>12}  {}\n", r.channel.name, host::allan::noise_term_name(j),
                 p.estimate, interval, line, parameter_unit(j, r.channel.unit));
      if (j == kRandomWalk && r.fit.random_walk_method == host::allan::RandomWalkMethod::BlockLikelihood) {
        // The value above is the block likelihood's; show the variance-domain one beside it.
        const auto& g = r.fit.random_walk_variance_domain;
        const std::string gls_interval =
            g.identified ? fmt::format("[{:.4g}, {:.4g}]", g.low, g.high) : fmt::format("not identified, < {:.3g}", g.high);
        fmt::print(table_out, "{:<10} {:<17} {:>12.4g} {:>26}  {:>12}  {} (variance-domain fit)\n", r.channel.name,
                   "random_walk_gls", g.estimate, gls_interval, "", parameter_unit(j, r.channel.unit));
      }
    }
    fmt::print(table_out, "{:<10} {:<17} {:>12.4g} {:>26}  {:>12}  {} (N sqrt(rate): the discrete-time sigma)\n",
               r.channel.name, "white_sigma_at_rate", r.fit.parameters[kWhite].estimate * std::sqrt(info.rate_hz), "", "",
               r.channel.unit);
  }
}

void write_files(const SeriesInfo& info, const std::vector<ChannelReport>& reports, const ReportFiles& files) {
  if (!files.csv_dir.empty()) {
    std::filesystem::create_directories(files.csv_dir);
    for (const ChannelReport& r : reports) {
      std::string csv = "tau_s,adev,ci_low,ci_high,terms,edf\n";
      for (const auto& t : r.fit.taus) {
        csv += fmt::format("{},{},{},{},{},{}\n", number(t.tau_s), number(std::sqrt(t.avar)), number(std::sqrt(t.avar_low)),
                           number(std::sqrt(t.avar_high)), t.terms, number(t.edf));
      }
      write_file(files.csv_dir + "/allan_" + r.channel.name + ".csv", csv);
    }
  }
  const std::string json = json_report(info, reports);
  if (!files.json.empty()) write_file(files.json, json);
  const double gyro_n = combined(reports, true, kWhite), gyro_k = combined(reports, true, kRandomWalk);
  const double accel_n = combined(reports, false, kWhite), accel_k = combined(reports, false, kRandomWalk);
  if (!files.kalibr.empty()) {
    std::string per_axis;
    for (const ChannelReport& r : reports) {
      per_axis += fmt::format("#   {}: noise density {:.6g}, random walk {:.6g}\n", r.channel.name,
                              r.fit.parameters[kWhite].estimate, r.fit.parameters[kRandomWalk].estimate);
    }
    write_file(files.kalibr,
               fmt::format("# Kalibr IMU noise model (continuous-time densities), from vimu allan.\n"
                           "# Combined value: the largest axis. Per axis:\n{}"
                           "accelerometer_noise_density: {:.6g}   # m/s^2/sqrt(Hz)\n"
                           "accelerometer_random_walk: {:.6g}     # m/s^3/sqrt(Hz)\n"
                           "gyroscope_noise_density: {:.6g}       # rad/s/sqrt(Hz)\n"
                           "gyroscope_random_walk: {:.6g}         # rad/s^2/sqrt(Hz)\n"
                           "rostopic: /imu0\nupdate_rate: {:.6g}\n",
                           per_axis, accel_n, accel_k, gyro_n, gyro_k, info.rate_hz));
  }
  if (!files.vins.empty()) {
    write_file(files.vins, fmt::format("# VINS-Mono / VINS-Fusion IMU noise (densities; combined = largest axis)\n"
                                       "acc_n: {:.6g}\ngyr_n: {:.6g}\nacc_w: {:.6g}\ngyr_w: {:.6g}\n",
                                       accel_n, gyro_n, accel_k, gyro_k));
  }
  if (!files.openvins.empty()) {
    write_file(files.openvins, fmt::format("%YAML:1.0\n# OpenVINS kalibr_imu_chain.yaml noise entries (combined = largest axis)\n"
                                           "imu0:\n  accelerometer_noise_density: {:.6g}\n  accelerometer_random_walk: {:.6g}\n"
                                           "  gyroscope_noise_density: {:.6g}\n  gyroscope_random_walk: {:.6g}\n"
                                           "  rostopic: /imu0\n  update_rate: {:.6g}\n",
                                           accel_n, accel_k, gyro_n, gyro_k, info.rate_hz));
  }
  if (!files.plot.empty()) {
    const std::string json_path = files.plot + ".json";
    write_file(json_path, json);
    run_plot_script("allan_plot.py", {json_path, files.plot});
    std::filesystem::remove(json_path);
  }
}

void write_reports(const SeriesInfo& info, const std::vector<ChannelReport>& reports, const ReportFiles& files,
                   std::FILE* table_out) {
  if (table_out != nullptr) print_table(info, reports, table_out);
  write_files(info, reports, files);
}

}  // namespace vimu::tools
