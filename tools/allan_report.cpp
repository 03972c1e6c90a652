#include "allan_report.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "vio/vio_files.hpp"

extern char** environ;

namespace vimu::tools {
namespace {

using host::allan::kBiasInstability;
using host::allan::kQuantization;
using host::allan::kRandomWalk;
using host::allan::kRateRamp;
using host::allan::kWhite;
using host::allan::TermKind;
using nlohmann::json;

bool si_unit(const std::string& unit) { return unit == "rad/s" || unit == "m/s^2"; }

json number_or_null(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

// Unidentified: no estimate, the 95 % upper bound as `high`.
json parameter_json(const host::allan::ParameterEstimate& p) {
  return {{"estimate", p.identified ? number_or_null(p.estimate) : json(nullptr)},
          {"low", p.identified ? number_or_null(p.low) : json(nullptr)},
          {"high", p.high > 0 ? number_or_null(p.high) : json(nullptr)},
          {"identified", p.identified}};
}

json model_json(const host::allan::ModelFit& m) {
  json terms = json::array();
  for (const host::allan::TermEstimate& e : m.terms) {
    const host::allan::TermInfo& info = host::allan::term_info(e.term.kind);
    json parameters = json::object();
    for (std::size_t p = 0; p < info.parameters; ++p) parameters[info.parameter_names[p]] = parameter_json(e.interval[p]);
    terms.push_back({{"term", info.name}, {"parameters", parameters}});
  }
  // Each term's share of the curve, as the Allan deviation it alone would give.
  json contributions = json::object();
  std::vector<int> seen(host::allan::kTermKinds, 0);
  for (std::size_t t = 0; t < m.model.terms.size() && t < m.contributions.size(); ++t) {
    const host::allan::TermInfo& info = host::allan::term_info(m.model.terms[t].kind);
    const int index = ++seen[static_cast<std::size_t>(info.kind)];
    const bool numbered = info.kind == TermKind::GaussMarkov || info.kind == TermKind::Sinusoid ||
                          info.kind == TermKind::Oscillation;
    json adev = json::array();
    for (double avar : m.contributions[t]) adev.push_back(std::sqrt(avar));
    contributions[std::string(info.name) + (numbered ? "_" + std::to_string(index) : "")] = adev;
  }
  json fit_adev = json::array();
  for (double avar : m.fit_avar) fit_adev.push_back(std::sqrt(avar));
  const auto& g = m.goodness;
  return {{"kind", host::allan::model_kind_name(m.kind)},
          {"structure", m.structure},
          {"filter_samples", m.model.filter_samples},
          {"terms", terms},
          {"fit_adev", fit_adev},
          {"contributions", contributions},
          {"goodness", {{"taus", g.taus}, {"within", g.within}, {"within_fraction", g.within_fraction()},
                        {"ratio_min", g.ratio_min}, {"ratio_max", g.ratio_max}, {"chi_squared", g.chi_squared},
                        {"dof", g.dof}, {"model_error", g.model_error}, {"fits", g.fits},
                        {"rule", "fits: the fitted ADEV inside the measured 95 % interval or within 5 % at >= 90 % of the "
                                 "taus with edf >= 2, and fit / measured within [0.77, 1.3] where edf >= 10"}}}};
}

json motion_json(const MotionReport& m) {
  return {{"mode", m.mode},
          {"still_s", m.still_s},
          {"moving_s", m.moving_s},
          {"still_runs", m.still_runs},
          {"outside_reference", m.outside_reference},
          {"full_fit", m.full_fit},
          {"white_source", host::motion::noise_source_label(m.white_source)},
          {"differences", {{"white_noise", parameter_json(m.differences.white)},
                           {"quantization", parameter_json(m.differences.quantization)},
                           {"white_near_nyquist", m.differences.white_near_nyquist},
                           {"terms", m.differences.terms}}}};
}

json channel_json(const SeriesInfo& info, const ChannelReport& r) {
  json j = {{"name", r.channel.name}, {"unit", r.channel.unit}, {"quantum", r.channel.scale},
            {"lsb", r.channel.lsb > 0 ? json(r.channel.lsb) : json(nullptr)}};
  if (!r.channel.not_analysed.empty()) {
    j["analysed"] = false;
    j["reason"] = r.channel.not_analysed;
    return j;
  }
  j["analysed"] = true;
  j["motion"] = motion_json(r.motion);
  j["white_noise_reported"] = parameter_json(reported_white(r));  // from motion.white_source
  if (!r.motion.full_fit) return j;
  json tau = json::array(), adev = json::array(), low = json::array(), high = json::array(), terms = json::array(),
       edf = json::array();
  for (const auto& t : r.fit.taus) {
    tau.push_back(t.tau_s);
    adev.push_back(std::sqrt(t.avar));
    low.push_back(std::sqrt(t.avar_low));
    high.push_back(std::sqrt(t.avar_high));
    terms.push_back(t.terms);
    edf.push_back(t.edf);
  }
  j.update(json{{"tau_s", tau}, {"adev", adev}, {"adev_low", low}, {"adev_high", high}, {"terms", terms}, {"edf", edf}});
  json parameters = json::object();
  for (std::size_t t = 0; t < host::allan::kNoiseTerms; ++t) parameters[host::allan::noise_term_name(t)] = parameter_json(r.fit.parameters[t]);
  j["parameters"] = parameters;  // the textbook fit (Q N B K R)
  j["random_walk_method"] = host::allan::random_walk_method_name(r.fit.random_walk_method);
  j["random_walk_variance_domain"] = parameter_json(r.fit.random_walk_variance_domain);
  const auto& white = r.fit.parameters[kWhite];
  j["discrete_white_sigma"] = white.identified ? json(white.estimate * std::sqrt(info.rate_hz)) : json(nullptr);
  j["line_method"] = {{"white_noise", r.line.white_noise}, {"random_walk", r.line.random_walk}};
  j["model"] = model_json(r.model);
  j["fit_adev"] = j["model"]["fit_adev"];  // beside adev, the chosen model's
  return j;
}

std::string show(const host::allan::ParameterEstimate& p) {
  if (p.identified) return fmt::format("{:>12.4g} {:>26}", p.estimate, fmt::format("[{:.4g}, {:.4g}]", p.low, p.high));
  return fmt::format("{:>12} {:>26}", "-", p.high > 0 ? fmt::format("not identified, < {:.3g}", p.high) : "not identified");
}

std::string self_directory() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::string() : exe.parent_path().string();
}

}  // namespace

void write_report_file(const std::string& path, const std::string& text) {
  if (path == "-") {
    fmt::print("{}", text);
    return;
  }
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

// Unit of a term's parameter for a channel measured in `unit` (rad/s, m/s^2 or another).
std::string parameter_unit(TermKind kind, std::size_t parameter, const std::string& unit) {
  const bool gyro = unit == "rad/s";
  const bool accel = unit == "m/s^2";
  switch (kind) {
    case TermKind::Quantization: return gyro ? "rad" : accel ? "m/s" : unit + " s";
    case TermKind::White: return gyro ? "rad/s/sqrt(Hz)" : accel ? "m/s^2/sqrt(Hz)" : unit + "/sqrt(Hz)";
    case TermKind::RandomWalk: return gyro ? "rad/s^2/sqrt(Hz)" : accel ? "m/s^3/sqrt(Hz)" : unit + " sqrt(Hz)";
    case TermKind::RateRamp: return gyro ? "rad/s^2" : accel ? "m/s^3" : unit + "/s";
    case TermKind::GaussMarkov: return parameter == 0 ? unit : "s";
    case TermKind::Sinusoid: return parameter == 0 ? unit : "Hz";
    case TermKind::Oscillation: return parameter == 0 ? unit : parameter == 1 ? "Hz" : "s";
    default: return unit;
  }
}

const host::allan::ParameterEstimate* model_white(const ChannelReport& r) {
  if (!r.motion.full_fit) return nullptr;
  for (const auto& e : r.model.terms) {
    if (e.term.kind == TermKind::White) return &e.interval[0];
  }
  return nullptr;
}


void fit_channel(ChannelReport& report, double rate_hz, bool extended) {
  report.line = host::allan::fixed_slope_line_method(report.fit.taus);
  host::allan::ModelFitOptions options;
  options.rounding_lsb = report.channel.lsb;
  report.model = extended ? host::allan::choose_model(report.fit, 1.0 / rate_hz, options)
                          : host::allan::textbook_fit(report.fit, 1.0 / rate_hz, options.rounding_lsb);
}

host::allan::ParameterEstimate reported_white(const ChannelReport& r) {
  if (r.motion.white_source == NoiseSource::Differences) return r.motion.differences.white;
  const host::allan::ParameterEstimate* white = model_white(r);
  if (white != nullptr) return *white;
  host::allan::ParameterEstimate none;
  none.high = std::numeric_limits<double>::infinity();
  return none;
}

NoiseSource choose_white_source(const ChannelReport& r) {
  const host::allan::ParameterEstimate* white = model_white(r);
  return host::motion::choose_white_source(r.motion.mode == "reference", white != nullptr && white->identified,
                                           r.motion.still_s, r.motion.moving_s, r.motion.differences.white.identified);
}

host::allan::FitOptions fit_options_from_terms(const std::string& terms) {
  host::allan::FitOptions options;
  if (terms == "all") return options;
  options.enabled = {false, false, false, false, false};
  for (char c : terms) {
    switch (c) {
      case 'Q': options.enabled[kQuantization] = true; break;
      case 'N': options.enabled[kWhite] = true; break;
      case 'B': options.enabled[kBiasInstability] = true; break;
      case 'K': options.enabled[kRandomWalk] = true; break;
      case 'R': options.enabled[kRateRamp] = true; break;
      case ',': break;
      default: throw std::invalid_argument(std::string("unknown noise term '") + c + "' (use Q, N, B, K, R or all)");
    }
  }
  return options;
}

std::string json_report(const SeriesInfo& info, const std::vector<ChannelReport>& reports, const StillRuns& runs, const VioOptions& vio) {
  json channels = json::array();
  for (const ChannelReport& r : reports) channels.push_back(channel_json(info, r));
  json out = {{"rate_hz", info.rate_hz}, {"samples", info.samples}, {"segments", info.segments}, {"channels", channels}};
  json listed = json::array();
  for (const auto& [first, last] : runs.listed) listed.push_back({first, last});
  out["still_runs"] = {{"count", runs.count}, {"listed", listed}, {"unit", "ns, first and last sample"}};
  try {
    const VioNoise n = vio_noise(reports, info.rate_hz, vio);
    auto value = [](const VioValue& v) { return json{{"value", v.value}, {"identified", v.identified}, {"note", v.note}}; };
    json axes = json::object();
    for (const VioAxis& a : n.axes) axes[a.channel] = {{"noise_density", value(a.noise_density)}, {"random_walk", value(a.random_walk)}};
    out["vio"] = {{"random_walk_rule", vio.covering_walk ? "covering" : "fitted"},
                  {"noise_density_rule", vio.density_with_fast_terms ? "with-fast" : "white"},
                  {"horizon_s", vio.horizon_s}, {"gyroscope_noise_density", value(n.gyro_noise_density)},
                  {"gyroscope_random_walk", value(n.gyro_random_walk)},
                  {"accelerometer_noise_density", value(n.accel_noise_density)},
                  {"accelerometer_random_walk", value(n.accel_random_walk)}, {"axes", axes}};
  } catch (const std::runtime_error& error) {
    out["vio"] = {{"error", error.what()}};  // e.g. a record of one axis, or of other units
  }
  return out.dump(1) + "\n";
}

// The still/moving split and the white noise while moving, before the full fit's terms.
void print_motion(const ChannelReport& r, std::FILE* out) {
  const MotionReport& m = r.motion;
  if (m.mode == "detect") {
    fmt::print(out, "{:<10} still {:.1f} s in {} runs, moving {:.1f} s; the full fit {}\n", r.channel.name, m.still_s,
               m.still_runs, m.moving_s, m.full_fit ? "is over the still runs only" : "did not run (no still samples)");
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
    fmt::print(out, "{:<10}   the differences see less noise near the Nyquist frequency than white noise gives (an output "
               "filter): they cannot give N\n", r.channel.name);
  }
  fmt::print(out, "{:<10}   white noise reported from: {}\n", r.channel.name, host::motion::noise_source_description(m.white_source));
}

void print_table(const SeriesInfo& info, const std::vector<ChannelReport>& reports, std::FILE* table_out) {
  fmt::print(table_out, "{} samples at {:.6g} Hz ({:.1f} s){}\n", info.samples, info.rate_hz,
             static_cast<double>(info.samples) / info.rate_hz,
             info.segments > 1 ? fmt::format(", {} segments", info.segments) : "");
  for (const ChannelReport& r : reports) {
    if (!r.channel.not_analysed.empty()) {
      fmt::print(table_out, "{:<10} not analysed: {}\n", r.channel.name, r.channel.not_analysed);
      continue;
    }
    print_motion(r, table_out);
    if (!r.motion.full_fit) continue;
    const auto& g = r.model.goodness;
    fmt::print(table_out, "{:<10} model {} ({}): {}; {:.0f} % of {} taus inside the measured intervals or 5 %, fit / measured "
               "{:.3f}-{:.3f}\n", r.channel.name, host::allan::model_kind_name(r.model.kind), r.model.structure,
               g.fits ? "fits" : "DOES NOT FIT", 100 * g.within_fraction(), g.taus, g.ratio_min, g.ratio_max);
    for (const auto& e : r.model.terms) {
      const host::allan::TermInfo& term = host::allan::term_info(e.term.kind);
      for (std::size_t p = 0; p < term.parameters; ++p) {
        const std::string name = term.parameters == 1 ? term.name : std::string(term.name) + "." + term.parameter_names[p];
        fmt::print(table_out, "{:<10}   {:<24} {}  {}\n", r.channel.name, name, show(e.interval[p]),
                   parameter_unit(e.term.kind, p, r.channel.unit));
      }
    }
    const auto& white = r.fit.parameters[kWhite];
    if (r.model.kind == host::allan::ModelKind::Textbook && white.identified) {
      fmt::print(table_out, "{:<10}   {:<24} {:>12.4g} {:>26}  {} (N sqrt(rate): the discrete-time sigma)\n", r.channel.name,
                 "white_sigma_at_rate", white.estimate * std::sqrt(info.rate_hz), "", r.channel.unit);
    }
    if (r.fit.random_walk_method == host::allan::RandomWalkMethod::BlockLikelihood && r.model.kind == host::allan::ModelKind::Textbook) {
      fmt::print(table_out, "{:<10}   {:<24} {}  {} (variance-domain fit)\n", r.channel.name, "random_walk_gls",
                 show(r.fit.random_walk_variance_domain), parameter_unit(TermKind::RandomWalk, 0, r.channel.unit));
    }
    fmt::print(table_out, "{:<10}   {:<24} N {:.4g}, K {:.4g} (kalibr_allan's line method)\n", r.channel.name, "line_method",
               r.line.white_noise, r.line.random_walk);
  }
}

void write_files(const SeriesInfo& info, const std::vector<ChannelReport>& reports, const ReportFiles& files,
                 const StillRuns& runs) {
  if (!files.csv_dir.empty()) {
    std::filesystem::create_directories(files.csv_dir);
    for (const ChannelReport& r : reports) {
      if (!r.channel.not_analysed.empty()) continue;
      std::string csv = "tau_s,adev,ci_low,ci_high,terms,edf,fit_adev\n";
      for (std::size_t i = 0; i < r.fit.taus.size(); ++i) {
        const auto& t = r.fit.taus[i];
        csv += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{},{:.6g},{:.9g}\n", t.tau_s, std::sqrt(t.avar), std::sqrt(t.avar_low),
                           std::sqrt(t.avar_high), t.terms, t.edf, std::sqrt(r.model.fit_avar[i]));
      }
      write_report_file(files.csv_dir + "/allan_" + r.channel.name + ".csv", csv);
    }
  }
  const std::string json_text = json_report(info, reports, runs, files.vio);
  if (!files.json.empty()) write_report_file(files.json, json_text);
  write_vio_config_files(info, reports, files);
  if (!files.plot.empty()) {
    const std::string json_path = files.plot + ".json";
    write_report_file(json_path, json_text);
    run_plot_script("allan_plot.py", {json_path, files.plot});
    std::filesystem::remove(json_path);
  }
}

void run_plot_script(const std::string& name, const std::vector<std::string>& arguments) {
  std::string script;
  const char* env = name == "allan_plot.py" ? std::getenv("VIMU_PLOT_SCRIPT") : nullptr;
  if (env != nullptr) script = env;
  const std::string installed = self_directory() + "/../share/vimu/" + name;
  for (const std::string& candidate : {installed, std::string(VIMU_DATA_DIR) + "/" + name, std::string(VIMU_SOURCE_DIR) + "/tools/" + name}) {
    if (script.empty() && std::filesystem::exists(candidate)) script = candidate;
  }
  if (script.empty()) throw std::runtime_error(name + " not found" + (name == "allan_plot.py" ? " (set VIMU_PLOT_SCRIPT)" : ""));
  std::vector<std::string> args = {std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3", script};
  args.insert(args.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) throw std::runtime_error("cannot run " + args[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("lost the plot process: " + std::string(std::strerror(errno)));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("plotting failed: " + script);
}

void write_reports(const SeriesInfo& info, const std::vector<ChannelReport>& reports, const ReportFiles& files,
                   std::FILE* table_out, const StillRuns& runs) {
  if (table_out != nullptr) print_table(info, reports, table_out);
  write_files(info, reports, files, runs);
}

}  // namespace vimu::tools
