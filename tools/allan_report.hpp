#pragma once
// The files `vimu allan`, `vimu calibrate` and `vimu host` write about noise: per-channel CSV,
// the JSON, the VIO configs (Kalibr imu.yaml, VINS, OpenVINS) and the plot (tools/allan_plot.py,
// run with posix_spawn). What they hold comes from host/analysis/noise_report.hpp.
#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "vimu/host/analysis/noise_report.hpp"
#include "vimu/host/vio/vio_files.hpp"

namespace vimu::tools {

struct ReportFiles {
  std::string csv_dir, json, plot;
  std::array<std::string, host::vio::kImuNoiseWriters.size()> noise_files;  // by host::vio::ImuNoiseFile; empty: not written
  host::analysis::VioOptions vio;
};

// The VIO noise files the report files name (host::vio::kImuNoiseWriters), from vio_noise.
void write_vio_config_files(const host::io::SeriesInfo& info, const std::vector<host::analysis::ChannelReport>& reports,
                            const ReportFiles& files);
// A report's text to `path` ("-": standard output); throws naming the file on a write error.
void write_report_file(const std::string& path, const std::string& text);
void write_files(const host::io::SeriesInfo& info, const std::vector<host::analysis::ChannelReport>& reports, const ReportFiles& files,
                 const host::analysis::StillRuns& runs = {});

// Runs one of vimu's plotting scripts with Debian's python3 (posix_spawn, an argument
// vector: no shell); found beside the installed program (../share/vimu) or in the source
// tree; throws if it is missing or fails.
void run_plot_script(const std::string& name, const std::vector<std::string>& arguments);

// The table (unless table_out is null), then the files asked for.
void write_reports(const host::io::SeriesInfo& info, const std::vector<host::analysis::ChannelReport>& reports, const ReportFiles& files,
                   std::FILE* table_out, const host::analysis::StillRuns& runs = {});

}  // namespace vimu::tools
