// vimu allan: Allan deviation and noise parameters of a recorded IMU (or any series), in
// one streaming pass with bounded memory.
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>

#include <fmt/core.h>
#include <fmt/format.h>

#include "allan_input.hpp"
#include "allan_report.hpp"
#include "progress_bar.hpp"
#include "profile/twin_profile.hpp"
#include "vimu/host/allan/block_likelihood.hpp"
#include "commands.hpp"

namespace vimu::tools {
namespace {

struct Settings {
  std::string input;
  ReadOptions read;
  std::string gaps = "refuse";
  std::string columns;
  unsigned levels_per_octave = 8;
  std::uint64_t overlap = 64;
  std::string terms = "all";
  ReportFiles files;
  std::string profile_out;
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

// Keeps the `limit` segments that span the most samples.
void keep_longest(std::vector<host::allan::BlockSeries>& kept, host::allan::BlockSeries segment, std::size_t limit) {
  auto span = [](const host::allan::BlockSeries& s) { return s.means.size() * s.block_length; };
  if (segment.means.size() < 2) return;
  if (kept.size() < limit) {
    kept.push_back(std::move(segment));
    return;
  }
  auto shortest = std::min_element(kept.begin(), kept.end(), [&](const auto& a, const auto& b) { return span(a) < span(b); });
  if (span(*shortest) < span(segment)) *shortest = std::move(segment);
}

// Every channel's merged estimates and kept block means, from one streaming pass.
struct Estimates {
  SeriesInfo info;
  std::vector<std::vector<host::allan::LevelEstimate>> merged;
  std::vector<std::vector<host::allan::BlockSeries>> blocks;  // raw units
};

// One estimator per channel and segment; finished segments are merged level by level, and
// the block means of the longest kMaxSegments segments kept for the likelihood of K.
Estimates estimate(const Settings& settings) {
  constexpr std::size_t kMaxSegments = 16;
  constexpr std::size_t kBuffer = 4096;
  const host::allan::EstimatorOptions estimator_options{settings.levels_per_octave, settings.overlap};
  Estimates out;
  std::vector<host::allan::StreamingAllan> estimators;
  std::vector<std::vector<std::int64_t>> buffers;
  auto flush = [&] {
    for (std::size_t c = 0; c < estimators.size(); ++c) {
      estimators[c].push(buffers[c].data(), buffers[c].size());
      buffers[c].clear();
    }
  };
  auto close_segment = [&] {
    flush();
    for (std::size_t c = 0; c < estimators.size(); ++c) {
      merge_levels(out.merged[c], estimators[c].estimates());
      keep_longest(out.blocks[c], host::allan::block_series(estimators[c].block_means(), 1.0), kMaxSegments);
      estimators[c] = host::allan::StreamingAllan(estimator_options);
    }
  };
  auto on_sample = [&](const std::vector<std::int64_t>& values) {
    if (estimators.empty()) {
      estimators.assign(values.size(), host::allan::StreamingAllan(estimator_options));
      out.merged.resize(values.size());
      out.blocks.resize(values.size());
      buffers.resize(values.size());
    }
    for (std::size_t c = 0; c < values.size(); ++c) buffers[c].push_back(values[c]);
    if (buffers[0].size() == kBuffer) flush();
  };
  ProgressBar progress("vimu allan");
  out.info = read_series(settings.input, settings.read, on_sample, close_segment, [&](double f) { progress.update(f); });
  progress.finish();
  close_segment();
  return out;
}

int run_allan(Settings& settings) {
  settings.read.gaps = settings.gaps == "split" ? GapPolicy::Split : GapPolicy::Refuse;
  if (!settings.columns.empty()) settings.read.columns = parse_columns(settings.columns);
  const host::allan::FitOptions fit = fit_options_from_terms(settings.terms);
  Estimates estimates = estimate(settings);
  const SeriesInfo& info = estimates.info;
  for (const std::string& note : info.notes) fmt::print(stderr, "vimu allan: {}\n", note);

  std::vector<ChannelReport> reports;
  for (std::size_t c = 0; c < info.channels.size(); ++c) {
    ChannelReport report;
    report.channel = info.channels[c];
    if (report.channel.not_analysed.empty()) {
      for (auto& segment : estimates.blocks[c]) {
        for (double& mean : segment.means) mean *= info.channels[c].scale;
      }
      report.fit = host::allan::fit_noise_model(estimates.merged[c], estimates.blocks[c], 1.0 / info.rate_hz,
                                                info.channels[c].scale, fit);
      fit_channel(report, info.rate_hz, settings.terms == "all");
    }
    reports.push_back(std::move(report));
  }
  // With --json - the JSON owns stdout; the table goes to stderr.
  std::FILE* table = settings.files.json == "-" ? stderr : stdout;
  write_reports(info, reports, settings.files, table);
  if (!settings.profile_out.empty()) {
    write_twin_profile(settings.profile_out, settings.input, info, reports, table);
  }
  return kExitOk;
}

}  // namespace

Command add_allan_command(CLI::App& app) {
  auto settings = std::make_shared<Settings>();
  CLI::App* command = app.add_subcommand(
      "allan",
      "Allan deviation and a noise model with 95 % intervals and a goodness-of-fit verdict of an IMU record (the "
      "textbook Q, N, B, K, R, or where they do not fit, Gauss-Markov terms, sinusoids, narrow-band oscillations and "
      "the output filter), streaming in bounded memory: EuRoC imu0 CSV (plain or gzip), candump -L logs of vimu frames, or plain columns");
  command->add_option("input", settings->input, "input file")->required()->check(CLI::ExistingFile);
  command->add_option("--format", settings->read.format, "auto | euroc | candump | columns")
      ->check(CLI::IsMember({"auto", "euroc", "candump", "columns"}))
      ->capture_default_str();
  command->add_option("--rate", settings->read.rate_hz, "sample rate in Hz (required for columns; default: from the timestamps)");
  command->add_option("--columns", settings->columns, "columns: zero-based indices to analyse, e.g. 1,2,3");
  command->add_option("--unit", settings->read.unit, "columns: unit of the values (rad/s, deg/s, m/s^2, g, 1)")
      ->capture_default_str();
  command->add_option("--gaps", settings->gaps, "refuse: stop at a gap in the timestamps; split: analyse the pieces and merge")
      ->check(CLI::IsMember({"refuse", "split"}))
      ->capture_default_str();
  command->add_option("--node", settings->read.node, "candump: node id")->check(CLI::Range(0, 15))->capture_default_str();
  command->add_option("--levels-per-octave", settings->levels_per_octave, "cluster sizes per octave")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  command->add_option("--overlap", settings->overlap,
                      "R: cluster size m is evaluated every max(1, m/R) samples; 0 = fully overlapping (memory grows)")
      ->capture_default_str();
  command->add_option("--terms", settings->terms,
                      "all: the textbook terms, or the extended model where they do not fit; or letters of Q N B K R "
                      "(only those textbook terms), e.g. NK")
      ->capture_default_str();
  command->add_option("--csv", settings->files.csv_dir, "write allan_<channel>.csv (tau, adev, ci_low, ci_high, terms, edf) here");
  command->add_option("--json", settings->files.json, "write all results as JSON to this file (- for stdout)");
  command->add_option("--kalibr", settings->files.kalibr, "write a Kalibr imu.yaml");
  command->add_option("--vins", settings->files.vins, "write a VINS-Mono/VINS-Fusion snippet (acc_n, acc_w, gyr_n, gyr_w)");
  command->add_option("--openvins", settings->files.openvins, "write an OpenVINS kalibr_imu_chain snippet");
  command->add_option("--plot", settings->files.plot,
                      "draw the Allan deviation with intervals, the fit and its residuals to this PNG");
  command->add_option("--profile-out", settings->profile_out,
                      "write the fitted noise as a device profile (a digital twin) for vimu emulate/synth/calibrate "
                      "--profile-file; needs the six channels of an IMU record");
  return {command, [settings]() {
            try {
              return run_allan(*settings);
            } catch (const InputError& error) {
              fmt::print(stderr, "vimu allan: {}\n", error.what());
              return kExitFailure;
            }
          }};
}

}  // namespace vimu::tools
