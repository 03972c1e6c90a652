// vimu calibrate: the Allan homework in one command. Emulates a static IMU through the
// firmware core (32-bit output) as fast as possible, runs the streaming estimator and the
// fit on all six axes, and prints set versus estimated values with 95 % intervals. With a
// profile file (e.g. a digital twin) every parameter of its model is checked: the profile's
// own ADEV against the measured one, and each parameter against a fit of the profile's
// structure.
#include <cmath>
#include <filesystem>
#include <memory>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "options/cli.hpp"
#include "options/vio_options.hpp"
#include "allan_report.hpp"
#include "commands.hpp"
#include "vimu/host/io/path_guard.hpp"
#include "fixed_point_convert.hpp"
#include "profile/profile_choice.hpp"
#include "vimu/host/profile/profile_model.hpp"
#include "profile_option.hpp"
#include "vimu/drivers/text_file.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/daemon/status.hpp"
#include "vimu/host/units.hpp"

namespace vimu::tools {
namespace {

using host::daemon::kChannelNames;

struct CalibrateSettings {
  std::string profile{firmware::kDefaultProfileName};
  std::string profile_file;
  double duration_s = 7200;
  std::uint64_t seed = 1;
  double gyro_n = -1, gyro_k = -1, accel_n = -1, accel_k = -1;  // < 0: the profile's
  std::string terms = "all";
  std::string out_dir;
  std::string json;
  VioChoice vio;
};

firmware::ImuConfig make_config(const CalibrateSettings& settings, const ChosenProfile& chosen) {
  firmware::ImuConfig config = chosen.config;
  config.encoding = firmware::Encoding::Fd;  // 32-bit values: the wire's rounding far below the noise
  config.seed = settings.seed;
  config.motion = firmware::MotionKind::Static;
  config.enabled_terms = firmware::kWhiteNoise | firmware::kBiasRandomWalk | firmware::kBiasInstability | firmware::kQuantization |
                         firmware::kQuantizationNoise | firmware::kSinusoids | firmware::kOscillations | firmware::kSaturation;
  auto override_value = [](double value, firmware::Q32& target) {
    if (value >= 0) target = to_q32(value);
  };
  for (auto& axis : config.gyro.axes) {
    override_value(settings.gyro_n, axis.white_noise_density);
    override_value(settings.gyro_k, axis.bias_random_walk_density);
  }
  for (auto& axis : config.accel.axes) {
    override_value(settings.accel_n, axis.white_noise_density);
    override_value(settings.accel_k, axis.bias_random_walk_density);
  }
  return config;
}

// Runs the emulator for `samples` and returns one fitted report per channel.
std::vector<host::analysis::ChannelReport> emulate_and_fit(firmware::ImuEmulator& imu, const firmware::ImuConfig& config,
                                                           std::uint64_t samples, const std::string& terms, host::io::SeriesInfo& info) {
  const double rate_hz = config.rate_hz;
  std::vector<host::allan::StreamingAllan> estimators(6);
  std::vector<std::vector<std::int64_t>> buffers(6);
  firmware::StepOutput out;
  for (std::uint64_t k = 0; k < samples; ++k) {
    imu.step(out);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      buffers[axis].push_back(out.sample.gyro_fs_q31[axis]);
      buffers[axis + 3].push_back(out.sample.accel_fs_q31[axis]);
    }
    if (buffers[0].size() == 4096 || k + 1 == samples) {
      for (std::size_t c = 0; c < 6; ++c) {
        estimators[c].push(buffers[c].data(), buffers[c].size());
        buffers[c].clear();
      }
    }
  }
  info.rate_hz = rate_hz;
  info.samples = samples;
  const double gyro_scale = host::gyro_full_scale_rad_s(imu.info()) / 2147483648.0;
  const double accel_scale = host::accel_full_scale_m_s2(imu.info()) / 2147483648.0;
  const host::allan::FitOptions fit = host::analysis::fit_options_from_terms(terms);
  std::vector<host::analysis::ChannelReport> reports;
  for (std::size_t c = 0; c < 6; ++c) {
    host::analysis::ChannelReport report;
    // The sensor's own LSB is known here (the profile's): the fit's rounding term.
    const double lsb = from_q32(c < 3 ? config.gyro.output_lsb : config.accel.output_lsb);
    report.channel = {kChannelNames[c], c < 3 ? "rad/s" : "m/s^2", c < 3, c < 3 ? gyro_scale : accel_scale, lsb, ""};
    info.channels.push_back(report.channel);
    const std::vector<host::allan::BlockSeries> blocks{host::allan::block_series(estimators[c].block_means(), report.channel.scale)};
    report.fit = host::allan::fit_noise_model(estimators[c].estimates(), blocks, 1.0 / rate_hz, report.channel.scale, fit);
    host::analysis::fit_channel(report, rate_hz, terms == "all");
    reports.push_back(std::move(report));
  }
  return reports;
}

// Built-in profiles: N and K, set against estimated, and the line method's.
void print_textbook_check(const firmware::ImuConfig& config, const std::vector<host::analysis::ChannelReport>& reports) {
  fmt::print("{:<8} {:<12} {:>11} {:>11} {:>26} {:>8} {:>11} {:>8}\n", "axis", "parameter", "set", "estimated", "95 % interval", "covered",
             "line method", "line err");
  for (std::size_t c = 0; c < 6; ++c) {
    const firmware::AxisErrors& set = c < 3 ? config.gyro.axes[c % 3] : config.accel.axes[c % 3];
    const double truth[2] = {from_q32(set.white_noise_density), from_q32(set.bias_random_walk_density)};
    const std::size_t terms[2] = {host::allan::kWhite, host::allan::kRandomWalk};
    const double line[2] = {reports[c].line.white_noise, reports[c].line.random_walk};
    for (int i = 0; i < 2; ++i) {
      const auto& p = reports[c].fit.parameters[terms[i]];
      const std::string interval =
          p.identified ? fmt::format("[{:.4g}, {:.4g}]", p.low, p.high) : fmt::format("(not identified) < {:.3g}", p.high);
      const bool covered = truth[i] >= (p.identified ? p.low : 0) && truth[i] <= p.high;
      fmt::print("{:<8} {:<12} {:>11.4g} {:>11} {:>26} {:>8} {:>11.4g} {:>+7.1f}%\n", kChannelNames[c], i == 0 ? "N" : "K", truth[i],
                 p.identified ? fmt::format("{:.4g}", p.estimate) : "-", interval, covered ? "yes" : "NO", line[i],
                 truth[i] > 0 ? 100 * (line[i] / truth[i] - 1) : 0.0);
    }
  }
  fmt::print("\nN in rad/s/sqrt(Hz) (gyro) and m/s^2/sqrt(Hz) (accel); K in rad/s^2/sqrt(Hz) and m/s^3/sqrt(Hz).\n");
}

// Profile files: the profile's ADEV against the measured one, and every parameter against a
// fit of the profile's own structure. Returns the same as JSON.
nlohmann::json print_profile_check(const host::profile::ProfileDescription& profile,
                                   const std::vector<host::analysis::ChannelReport>& reports, double rate_hz) {
  nlohmann::json check = nlohmann::json::array();
  fmt::print("{:<8} {:<24} {:>11} {:>11} {:>26} {:>8}\n", "axis", "parameter", "set", "estimated", "95 % interval", "covered");
  for (std::size_t c = 0; c < 6; ++c) {
    const host::profile::ProfileSensor& sensor = c < 3 ? profile.gyro : profile.accel;
    const host::allan::Model model = host::profile::allan_model(sensor.axes[c % 3], sensor.output_lsb);
    const auto& taus = reports[c].fit.taus;
    std::vector<double> theory(taus.size()), theory_adev(taus.size());
    for (std::size_t i = 0; i < taus.size(); ++i) {
      theory[i] = model.avar(taus[i].cluster_size, 1.0 / rate_hz);
      theory_adev[i] = std::sqrt(theory[i]);
    }
    const host::allan::GoodnessOfFit g = host::allan::goodness_of_fit(taus, theory);
    fmt::print("{:<8} the profile's ADEV: {:.0f} % of {} taus inside the measured intervals or 5 %, profile / measured {:.3f}-{:.3f}\n",
               kChannelNames[c], 100 * g.within_fraction(), g.taus, g.ratio_min, g.ratio_max);
    nlohmann::json parameters = nlohmann::json::array();
    const host::allan::ModelFit fit = host::allan::fit_structure(taus, 1.0 / rate_hz, model);
    for (std::size_t t = 0; t < fit.terms.size() && t < model.terms.size(); ++t) {
      const host::allan::TermInfo& info = host::allan::term_info(model.terms[t].kind);
      if (!info.fitted) continue;
      for (std::size_t p = 0; p < info.parameters; ++p) {
        const auto& e = fit.terms[t].interval[p];
        const double set = model.terms[t].value[p];
        const bool covered = set >= e.low && set <= e.high;
        const std::string name = std::string(info.name) + (info.parameters > 1 ? std::string(".") + info.parameter_names[p] : "");
        fmt::print("{:<8} {:<24} {:>11.4g} {:>11} {:>26} {:>8}\n", kChannelNames[c], name, set,
                   e.identified ? fmt::format("{:.4g}", e.estimate) : "-",
                   e.identified ? fmt::format("[{:.4g}, {:.4g}]", e.low, e.high) : fmt::format("(not identified) < {:.3g}", e.high),
                   covered ? "yes" : "NO");
        parameters.push_back({{"term", info.name},
                              {"parameter", info.parameter_names[p]},
                              {"set", set},
                              {"estimate", e.identified ? nlohmann::json(e.estimate) : nlohmann::json()},
                              {"low", e.low},
                              {"high", e.high},
                              {"identified", e.identified},
                              {"covered", covered}});
      }
    }
    check.push_back({{"channel", kChannelNames[c]},
                     {"profile_adev",
                      {{"within", g.within_fraction()},
                       {"taus", g.taus},
                       {"ratio_min", g.ratio_min},
                       {"ratio_max", g.ratio_max},
                       {"adev", theory_adev}}},
                     {"parameters", parameters}});
  }
  return check;
}

int run_calibrate(const CalibrateSettings& settings) {
  const std::string dir = settings.out_dir.empty() ? std::string() : settings.out_dir + "/";
  host::io::refuse_outputs_over_inputs({{"--profile-file", settings.profile_file}},
                                       {{"--json", settings.json},
                                        {"--out-dir's imu.yaml", dir.empty() ? "" : dir + "imu.yaml"},
                                        {"--out-dir's allan.json", dir.empty() ? "" : dir + "allan.json"},
                                        {"--out-dir's allan.png", dir.empty() ? "" : dir + "allan.png"}});
  const ChosenProfile chosen = choose_profile(settings.profile, settings.profile_file);
  const firmware::ImuConfig config = make_config(settings, chosen);
  firmware::ImuEmulator imu;
  if (const auto error = imu.configure(config); error != firmware::ConfigError::None) {
    throw std::runtime_error(std::string("bad configuration: ") + imu.error_detail());
  }
  const auto samples = static_cast<std::uint64_t>(settings.duration_s * config.rate_hz);
  if (samples < 1000) throw std::runtime_error("duration too short: fewer than 1000 samples");
  host::io::SeriesInfo info;
  const std::vector<host::analysis::ChannelReport> reports = emulate_and_fit(imu, config, samples, settings.terms, info);
  fmt::print("vimu calibrate: profile {}, static, {} Hz, {:.0f} s, seed {}\n\n", chosen.name, config.rate_hz, settings.duration_s,
             settings.seed);
  nlohmann::json check;
  if (chosen.file) {
    check = print_profile_check(*chosen.file, reports, config.rate_hz);
  } else {
    print_textbook_check(config, reports);
  }
  ReportFiles files;
  files.vio = settings.vio.options();
  if (!settings.out_dir.empty()) {
    std::filesystem::create_directories(settings.out_dir);
    files.noise_files[host::vio::index(host::vio::ImuNoiseFile::Kalibr)] = settings.out_dir + "/imu.yaml";
    files.json = settings.out_dir + "/allan.json";
    files.csv_dir = settings.out_dir;
    files.plot = settings.out_dir + "/allan.png";
  }
  write_files(info, reports, files);  // the table above replaces write_reports' own
  if (!settings.json.empty()) {
    nlohmann::json report = nlohmann::json::parse(host::analysis::json_report(info, reports, {}, files.vio));
    if (chosen.file) report["profile_check"] = check;
    drivers::write_text_file(settings.json, report.dump(1) + "\n");
  }
  if (!settings.out_dir.empty()) fmt::print("wrote {0}/imu.yaml, {0}/allan.json, {0}/allan_*.csv, {0}/allan.png\n", settings.out_dir);
  return kExitOk;
}

}  // namespace

Command add_calibrate_command(cli::App& app) {
  auto settings = std::make_shared<CalibrateSettings>();
  cli::App* command =
      app.add_subcommand("calibrate",
                         "Emulate a static IMU through the firmware core, estimate its noise (streaming Allan + fit) and compare with the "
                         "values set (with --profile-file: every parameter of the profile's model)");
  cli::Option* profile_option = add_profile_option(*command, settings->profile, "device profile")->capture_default_str();
  add_profile_file_option(*command, settings->profile_file, profile_option);
  add_number_option(*command, "--duration", settings->duration_s, "seconds of data to emulate", {1.0, 7.0 * 86400.0})
      ->capture_default_str();
  add_number_option(*command, "--seed", settings->seed, "random seed", {std::uint64_t{0}, std::numeric_limits<std::uint64_t>::max()})
      ->capture_default_str();
  add_number_option(*command, "--gyro-n", settings->gyro_n, "gyro white noise density, rad/s/sqrt(Hz) (default: the profile's)",
                    {0.0, 1.0});
  add_number_option(*command, "--gyro-k", settings->gyro_k, "gyro bias random walk, rad/s^2/sqrt(Hz)", {0.0, 1.0});
  add_number_option(*command, "--accel-n", settings->accel_n, "accel white noise density, m/s^2/sqrt(Hz)", {0.0, 10.0});
  add_number_option(*command, "--accel-k", settings->accel_k, "accel bias random walk, m/s^3/sqrt(Hz)", {0.0, 10.0});
  command
      ->add_option("--terms", settings->terms,
                   "noise terms to fit: all (the textbook terms, or the extended model where they do not fit), or "
                   "letters of Q N B K R")
      ->capture_default_str();
  command->add_option("--out-dir", settings->out_dir, "write imu.yaml, allan.json, per-axis CSV and allan.png here");
  command->add_option("--json", settings->json, "write the results as JSON (with --profile-file: and the profile check)");
  add_vio_options(*command, settings->vio);
  return {command, [settings]() { return run_calibrate(*settings); }};
}

}  // namespace vimu::tools
