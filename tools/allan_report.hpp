#pragma once
// What `vimu allan` and `vimu calibrate` write: the table, per-channel CSV, JSON, Kalibr
// imu.yaml, VINS and OpenVINS snippets, and the plot (tools/allan_plot.py).
#include <cstdio>
#include <string>
#include <vector>

#include "allan_input.hpp"
#include "vimu/host/allan/noise_fit.hpp"

namespace vimu::tools {

struct ChannelReport {
  Channel channel;
  host::allan::FitResult fit;
  host::allan::LineMethodResult line;
};

struct ReportFiles {
  std::string csv_dir, json, kalibr, vins, openvins, plot;
};

// The fit's terms from a --terms value: "all", or letters of Q N B K R (commas allowed).
// Throws std::invalid_argument naming an unknown letter.
host::allan::FitOptions fit_options_from_terms(const std::string& terms);

// Adds one segment's estimates into the running merge (weighted by their term counts).
void merge_levels(std::vector<host::allan::LevelEstimate>& into, const std::vector<host::allan::LevelEstimate>& from);

void print_table(const SeriesInfo& info, const std::vector<ChannelReport>& reports, std::FILE* table_out);
void write_files(const SeriesInfo& info, const std::vector<ChannelReport>& reports, const ReportFiles& files);
// Runs one of vimu's plotting scripts (installed in share/vimu, or from the source tree)
// with Debian's python3; throws if it is missing or fails.
void run_plot_script(const std::string& name, const std::vector<std::string>& arguments);

// The table (unless table_out is null), then the files asked for.
void write_reports(const SeriesInfo& info, const std::vector<ChannelReport>& reports, const ReportFiles& files,
                   std::FILE* table_out);

}  // namespace vimu::tools
