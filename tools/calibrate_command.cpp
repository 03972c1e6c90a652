// vimu calibrate: the Allan homework in one command. Emulates a static IMU through the
// firmware core (32-bit output) as fast as possible, runs the streaming estimator and the
// fit on all six axes, and prints set versus estimated values with 95 % intervals.
#include <cmath>
#include <filesystem>
#include <memory>

#include <fmt/core.h>

#include "allan_report.hpp"
#include "fixed_point_convert.hpp"
#include "vimu/host/allan/block_likelihood.hpp"
#include "commands.hpp"
#include "profile_option.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/host/units.hpp"

namespace vimu::tools {
namespace {

struct Settings {
  std::string profile{firmware::kDefaultProfileName};
  double duration_s = 7200;
  std::uint64_t seed = 1;
  double gyro_n = -1, gyro_k = -1, accel_n = -1, accel_k = -1;  // < 0: the profile's
  std::string terms = "all";
  std::string out_dir;
};


int run_calibrate(const Settings& settings) {
  const firmware::DeviceProfile& profile = *firmware::find_profile(settings.profile);
  firmware::ImuConfig config = firmware::config_from_profile(profile);
  config.encoding = firmware::Encoding::Fd;  // 32-bit values: quantization far below the noise
  config.seed = settings.seed;
  config.motion = firmware::MotionKind::Static;
  config.enabled_terms = firmware::kWhiteNoise | firmware::kBiasRandomWalk | firmware::kBiasInstability |
                         firmware::kQuantization | firmware::kSaturation;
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
  firmware::ImuEmulator imu;
  if (const auto error = imu.configure(config); error != firmware::ConfigError::None) {
    throw std::runtime_error(std::string("bad configuration: ") + imu.error_detail());
  }
  const auto samples = static_cast<std::uint64_t>(settings.duration_s * config.rate_hz);
  if (samples < 1000) throw std::runtime_error("duration too short: fewer than 1000 samples");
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
  SeriesInfo info;
  info.rate_hz = config.rate_hz;
  info.samples = samples;
  const protocol::DeviceInfo& device = imu.info();
  const double gyro_scale = host::gyro_full_scale_rad_s(device) / 2147483648.0;
  const double accel_scale = host::accel_full_scale_m_s2(device) / 2147483648.0;
  std::vector<ChannelReport> reports;
  const host::allan::FitOptions fit = fit_options_from_terms(settings.terms);
  const char* names[6] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};
  for (std::size_t c = 0; c < 6; ++c) {
    ChannelReport report;
    report.channel = {names[c], c < 3 ? "rad/s" : "m/s^2", c < 3, c < 3 ? gyro_scale : accel_scale, 0.0, ""};
    info.channels.push_back(report.channel);
    const std::vector<host::allan::BlockSeries> blocks{host::allan::block_series(estimators[c].block_means(), report.channel.scale)};
    report.fit = host::allan::fit_noise_model(estimators[c].estimates(), blocks, 1.0 / config.rate_hz, report.channel.scale, fit);
    fit_channel(report, config.rate_hz, settings.terms == "all");
    reports.push_back(std::move(report));
  }
  fmt::print("vimu calibrate: profile {}, static, {} Hz, {:.0f} s, seed {}\n\n", profile.name, config.rate_hz,
             settings.duration_s, settings.seed);
  fmt::print("{:<8} {:<12} {:>11} {:>11} {:>26} {:>8} {:>11} {:>8}\n", "axis", "parameter", "set", "estimated",
             "95 % interval", "covered", "line method", "line err");
  for (std::size_t c = 0; c < 6; ++c) {
    const firmware::AxisErrors& set = c < 3 ? config.gyro.axes[c % 3] : config.accel.axes[c % 3];
    const double truth[2] = {from_q32(set.white_noise_density), from_q32(set.bias_random_walk_density)};
    const std::size_t terms[2] = {host::allan::kWhite, host::allan::kRandomWalk};
    const double line[2] = {reports[c].line.white_noise, reports[c].line.random_walk};
    for (int i = 0; i < 2; ++i) {
      const auto& p = reports[c].fit.parameters[terms[i]];
      const std::string interval = p.identified ? fmt::format("[{:.4g}, {:.4g}]", p.low, p.high)
                                                : fmt::format("(not identified) < {:.3g}", p.high);
      const bool covered = truth[i] >= (p.identified ? p.low : 0) && truth[i] <= p.high;
      fmt::print("{:<8} {:<12} {:>11.4g} {:>11} {:>26} {:>8} {:>11.4g} {:>+7.1f}%\n", names[c], i == 0 ? "N" : "K",
                 truth[i], p.identified ? fmt::format("{:.4g}", p.estimate) : "-", interval, covered ? "yes" : "NO", line[i],
                 truth[i] > 0 ? 100 * (line[i] / truth[i] - 1) : 0.0);
    }
  }
  fmt::print("\nN in rad/s/sqrt(Hz) (gyro) and m/s^2/sqrt(Hz) (accel); K in rad/s^2/sqrt(Hz) and m/s^3/sqrt(Hz).\n");
  ReportFiles files;
  if (!settings.out_dir.empty()) {
    std::filesystem::create_directories(settings.out_dir);
    files.kalibr = settings.out_dir + "/imu.yaml";
    files.json = settings.out_dir + "/allan.json";
    files.csv_dir = settings.out_dir;
    files.plot = settings.out_dir + "/allan.png";
  }
  write_files(info, reports, files);  // the table above replaces write_reports' own
  if (!settings.out_dir.empty()) fmt::print("wrote {0}/imu.yaml, {0}/allan.json, {0}/allan_*.csv, {0}/allan.png\n", settings.out_dir);
  return kExitOk;
}

}  // namespace

Command add_calibrate_command(CLI::App& app) {
  auto settings = std::make_shared<Settings>();
  CLI::App* command = app.add_subcommand(
      "calibrate",
      "Emulate a static IMU through the firmware core, estimate its noise (streaming Allan + fit) and compare with the "
      "values set");
  add_profile_option(*command, settings->profile, "device profile")->capture_default_str();
  command->add_option("--duration", settings->duration_s, "seconds of data to emulate")->capture_default_str();
  command->add_option("--seed", settings->seed, "random seed")->capture_default_str();
  command->add_option("--gyro-n", settings->gyro_n, "gyro white noise density, rad/s/sqrt(Hz) (default: the profile's)");
  command->add_option("--gyro-k", settings->gyro_k, "gyro bias random walk, rad/s^2/sqrt(Hz)");
  command->add_option("--accel-n", settings->accel_n, "accel white noise density, m/s^2/sqrt(Hz)");
  command->add_option("--accel-k", settings->accel_k, "accel bias random walk, m/s^3/sqrt(Hz)");
  command->add_option("--terms", settings->terms, "noise terms to fit: all, or letters of Q N B K R")->capture_default_str();
  command->add_option("--out-dir", settings->out_dir, "write imu.yaml, allan.json, per-axis CSV and allan.png here");
  return {command, [settings]() { return run_calibrate(*settings); }};
}

}  // namespace vimu::tools
