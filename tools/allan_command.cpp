// vimu allan: Allan deviation and noise parameters of a recorded IMU (or any series), in
// one streaming pass with bounded memory.
#include <cmath>
#include <algorithm>
#include <utility>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>

#include <fmt/core.h>
#include <fmt/format.h>

#include "options/cli.hpp"
#include "options/vio_options.hpp"
#include "vimu/drivers/candump_log.hpp"
#include "vimu/host/io/record_reader.hpp"
#include "vimu/host/analysis/allan_pipeline.hpp"
#include "vimu/host/io/path_guard.hpp"
#include "allan_report.hpp"
#include "vimu/host/analysis/parallel_for.hpp"
#include "progress_bar.hpp"
#include "profile/profile_config.hpp"
#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/segmented_allan.hpp"
#include "vimu/host/motion/reference_imu.hpp"
#include "vimu/host/motion/still_detector.hpp"
#include "commands.hpp"

namespace vimu::tools {
namespace {

// The candump line format (the drivers') for the record reader, which reads no link format.
host::io::CanLogFormat candump_log_format() {
  host::io::CanLogFormat format;
  format.max_line_bytes = drivers::candump::kMaxLineBytes;
  format.parse = [line = drivers::candump::LogLine{}](std::string_view text, host::io::CanLogLine& out) mutable -> std::string {
    using Kind = host::io::CanLogLine::Kind;
    const drivers::candump::ParseError error = drivers::candump::parse_line(text, line);
    out.kind = Kind::Blank;
    if (error == drivers::candump::ParseError::Empty) return "";
    if (error != drivers::candump::ParseError::None) return drivers::candump::describe(error);
    out.kind = line.error_frame ? Kind::Error : line.remote ? Kind::Remote : Kind::Data;
    out.frame = line.frame;
    return "";
  };
  return format;
}

struct Settings {
  std::string input;
  host::io::ReadOptions read;
  std::string gaps = "refuse";
  std::string columns;
  unsigned levels_per_octave = 8;
  std::uint64_t overlap = 64;
  std::string terms = "all";
  ReportFiles files;
  VioChoice vio;
  std::string profile_out;
  std::string full_scale;
  std::string motion = "auto";
  std::string reference;
  double gravity_m_s2 = 9.81;
  double knot_spacing_s = 0.05;
};

std::vector<int> parse_columns(const std::string& text) {
  std::vector<int> columns;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t comma = text.find(',', start);
    columns.push_back(std::stoi(text.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return columns;
}

host::analysis::Estimates estimate(const Settings& settings) {
  std::optional<host::motion::ReferenceImu> reference;
  if (!settings.reference.empty()) {
    // CLI11's ranges let NaN through.
    if (!(settings.gravity_m_s2 >= 0.1 && settings.gravity_m_s2 <= 100)) {
      throw host::io::InputError("--gravity must be a number in [0.1, 100] m/s^2");
    }
    if (!(settings.knot_spacing_s >= 0.001 && settings.knot_spacing_s <= 10)) {
      throw host::io::InputError("--knot-spacing must be a number in [0.001, 10] s");
    }
    host::motion::ReferenceOptions options;
    options.gravity_m_s2 = settings.gravity_m_s2;
    options.knot_spacing_ns = std::llround(settings.knot_spacing_s * 1e9);
    try {
      reference.emplace(settings.reference, options);
    } catch (const std::exception& error) {
      throw host::io::InputError(std::string("--reference: ") + error.what());
    }
  }
  host::analysis::Pipeline pipeline({settings.motion == "auto", settings.levels_per_octave, settings.overlap},
                                    reference ? &*reference : nullptr);
  ProgressBar progress("vimu allan");
  host::io::SeriesInfo info = host::io::read_series(
      settings.input, settings.read,
      [&](const host::io::SeriesInfo& i, std::int64_t t, const std::vector<std::int64_t>& v) { pipeline.add(i, t, v.data()); },
      [&] { pipeline.gap(); }, [&](double f) { progress.update(f); });
  progress.finish();
  return pipeline.finish(std::move(info));
}

int run_allan(Settings& settings) {
  const ReportFiles& f = settings.files;
  std::vector<host::io::NamedPath> outputs{{"--json", f.json}};
  for (std::size_t i = 0; i < host::vio::kImuNoiseWriters.size(); ++i)
    outputs.push_back({host::vio::kImuNoiseWriters[i].option, f.noise_files[i]});
  outputs.push_back({"--plot", f.plot});
  outputs.push_back({"--profile-out", settings.profile_out});
  host::io::refuse_outputs_over_inputs({{"the input", settings.input}, {"--reference", settings.reference}}, outputs);
  settings.read.gaps = settings.gaps == "split" ? host::io::GapPolicy::Split : host::io::GapPolicy::Refuse;
  if (!settings.columns.empty()) settings.read.columns = parse_columns(settings.columns);
  settings.read.can_log = candump_log_format();
  host::profile::TwinRanges ranges;
  if (!settings.full_scale.empty()) {
    if (settings.profile_out.empty()) throw host::io::InputError("--full-scale is the twin's range: it needs --profile-out");
    ranges = parse_full_scale(settings.full_scale);
  }
  host::allan::FitOptions fit = host::analysis::fit_options_from_terms(settings.terms);
  host::allan::CovarianceCache covariance_cache;  // the channels share their levels
  fit.covariance_cache = &covariance_cache;
  host::analysis::Estimates estimates = estimate(settings);
  const host::io::SeriesInfo& info = estimates.info;
  for (const std::string& note : info.notes) fmt::print(stderr, "vimu allan: {}\n", note);
  if (info.samples < host::analysis::kMinimumFitSamples) {
    throw host::io::InputError(
        fmt::format("{}: {} samples are too few for a noise fit: at least {} (four octaves of cluster "
                    "sizes, each with an edf of 2 or more)",
                    settings.input, info.samples, host::analysis::kMinimumFitSamples));
  }

  // Each channel's fit is independent: one per core.
  std::vector<host::analysis::ChannelReport> reports(info.channels.size());
  host::analysis::parallel_for(info.channels.size(), [&](std::size_t c) {
    host::analysis::ChannelReport& report = reports[c];
    report.channel = info.channels[c];
    if (c < estimates.motion.size()) report.motion = estimates.motion[c];
    if (report.channel.not_analysed.empty() && report.motion.full_fit) {
      report.fit = host::allan::fit_noise_model(estimates.merged[c], estimates.blocks[c], 1.0 / info.rate_hz, info.channels[c].scale, fit);
      host::analysis::fit_channel(report, info.rate_hz, settings.terms == "all");
    }
    report.motion.white_source = host::analysis::choose_white_source(report);
  });
  // With --json - the JSON owns stdout; the table goes to stderr.
  std::FILE* table = settings.files.json == "-" ? stderr : stdout;
  ReportFiles files = settings.files;
  files.vio = settings.vio.options();
  write_reports(info, reports, files, table, {estimates.still_runs, estimates.still_run_count});
  if (!settings.profile_out.empty()) {
    write_twin_profile(settings.profile_out, settings.input, info, reports, ranges, table);
  }
  return kExitOk;
}

// Where the results go: the tables, the calibration files, the plot and the twin profile.
void add_allan_output_options(cli::App& command, Settings& settings) {
  command.add_option("--csv", settings.files.csv_dir, "write allan_<channel>.csv (tau, adev, ci_low, ci_high, terms, edf) here");
  command.add_option("--json", settings.files.json, "write all results as JSON to this file (- for stdout)");
  for (std::size_t i = 0; i < host::vio::kImuNoiseWriters.size(); ++i) {
    command.add_option(host::vio::kImuNoiseWriters[i].option, settings.files.noise_files[i], host::vio::kImuNoiseWriters[i].description);
  }
  add_vio_options(command, settings.vio);
  command.add_option("--plot", settings.files.plot, "draw the Allan deviation with intervals, the fit and its residuals to this PNG");
  command.add_option("--profile-out", settings.profile_out,
                     "write the fitted noise as a device profile (a digital twin) for vimu emulate/synth/calibrate "
                     "--profile-file; needs the six channels of an IMU record");
  command.add_option("--full-scale", settings.full_scale,
                     "--profile-out: the part's ranges DPS,G (e.g. 300,18); default: the smallest common ranges holding "
                     "1.5 x the record's largest values (the classic CAN wire resolves full scale / 32768)");
}

}  // namespace

Command add_allan_command(cli::App& app) {
  auto settings = std::make_shared<Settings>();
  cli::App* command = app.add_subcommand(
      "allan",
      "Allan deviation and a noise model with 95 % intervals and a goodness-of-fit verdict of an IMU record (the "
      "textbook Q, N, B, K, R, or where they do not fit, Gauss-Markov terms, sinusoids, narrow-band oscillations and "
      "the output filter), streaming in bounded memory: EuRoC imu0 CSV (plain or gzip), candump -L logs of vimu frames, or plain columns");
  command->add_option("input", settings->input, "input file")->required()->check(cli::ExistingFile);
  command->add_option("--format", settings->read.format, "auto | euroc | candump | columns")
      ->check(cli::IsMember({"auto", "euroc", "candump", "columns"}))
      ->capture_default_str();
  add_number_option(*command, "--rate", settings->read.rate_hz, "sample rate in Hz (required for columns; default: from the timestamps)",
                    {0.0, 1e6});
  command->add_option("--columns", settings->columns, "columns: zero-based indices to analyse, e.g. 1,2,3");
  command->add_option("--unit", settings->read.unit, "columns: unit of the values (rad/s, deg/s, m/s^2, g, 1)")->capture_default_str();
  command->add_option("--gaps", settings->gaps, "refuse: stop at a gap in the timestamps; split: analyse the pieces and merge")
      ->check(cli::IsMember({"refuse", "split"}))
      ->capture_default_str();
  command
      ->add_option("--motion", settings->motion,
                   "auto: find the still periods (the full fit uses them only; the white noise also comes from "
                   "differences, valid while moving); still: the record is static, every sample enters the fit")
      ->check(cli::IsMember({"auto", "still"}))
      ->capture_default_str();
  command
      ->add_option("--reference", settings->reference,
                   "the true motion (TUM, EuRoC ground truth or vimu emulate --truth CSV): analyse measured - ideal IMU "
                   "(spline as vimu synth), every term while moving")
      ->check(cli::ExistingFile);
  add_number_option(*command, "--gravity", settings->gravity_m_s2, "--reference: gravity in m/s^2, world z up (a truth file's own wins)",
                    {0.1, kMaxGravity_m_s2})
      ->capture_default_str();
  add_number_option(*command, "--knot-spacing", settings->knot_spacing_s, "--reference: spline knot spacing in seconds (as vimu synth)",
                    {0.001, 10.0})
      ->capture_default_str();
  add_number_option(*command, "--node", settings->read.node, "candump: node id", {std::uint16_t{0}, std::uint16_t{15}})
      ->capture_default_str();
  add_number_option(*command, "--levels-per-octave", settings->levels_per_octave, "cluster sizes per octave", {1U, 64U})
      ->capture_default_str();
  add_number_option(*command, "--overlap", settings->overlap,
                    "R: cluster size m is evaluated every max(1, m/R) samples; 0 = fully overlapping (memory grows)",
                    {std::uint64_t{0}, std::uint64_t{4096}})
      ->capture_default_str();
  command
      ->add_option("--terms", settings->terms,
                   "all: the textbook terms, or the extended model where they do not fit; or letters of Q N B K R "
                   "(only those textbook terms), e.g. NK")
      ->capture_default_str();
  add_allan_output_options(*command, *settings);
  return {command, [settings]() {
            try {
              return run_allan(*settings);
            } catch (const host::io::InputError& error) {
              fmt::print(stderr, "vimu allan: {}\n", error.what());
              return kExitFailure;
            }
          }};
}

}  // namespace vimu::tools
