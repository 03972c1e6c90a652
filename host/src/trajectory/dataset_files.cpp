#include "vimu/host/trajectory/dataset_files.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "vimu/host/geometry/so3.hpp"
#include "vimu/host/text/line_reader.hpp"

namespace vimu::host::trajectory {
namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

std::string where(const std::string& path, std::size_t line) { return path + ":" + std::to_string(line) + ": "; }

// A decimal number of seconds to nanoseconds without going through double (TUM stamps such
// as 1305031098.6659 need 19 significant digits).
bool seconds_to_ns(const std::string& text, std::int64_t& out) {
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) negative = text[i++] == '-';
  std::int64_t whole = 0, fraction = 0;
  int digits = 0, fraction_digits = 0;
  for (; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])) != 0; ++i, ++digits) {
    whole = whole * 10 + (text[i] - '0');
    if (whole > 9000000000LL) return false;  // past the year 2255: int64 ns would overflow
  }
  if (i < text.size() && text[i] == '.') {
    for (++i; i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])) != 0; ++i) {
      if (fraction_digits < 9) {
        fraction = fraction * 10 + (text[i] - '0');
        ++fraction_digits;
      }
    }
  }
  if (i != text.size() || digits + fraction_digits == 0) return false;
  for (int k = fraction_digits; k < 9; ++k) fraction *= 10;
  out = whole * 1000000000LL + fraction;
  if (negative) out = -out;
  return true;
}

bool parse_int64(const std::string& text, std::int64_t& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  out = value;
  return true;
}

std::vector<std::string> split_fields(const std::string& line, bool commas) {
  std::vector<std::string> fields;
  if (commas) {
    std::stringstream stream(line);
    std::string field;
    while (std::getline(stream, field, ',')) {
      const auto first = field.find_first_not_of(" \t\r");
      const auto last = field.find_last_not_of(" \t\r");
      fields.push_back(first == std::string::npos ? std::string() : field.substr(first, last - first + 1));
    }
  } else {
    std::stringstream stream(line);
    std::string field;
    while (stream >> field) fields.push_back(field);
  }
  return fields;
}

double parse_number(const std::string& path, std::size_t line, const std::string& text, std::size_t column) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') {
    throw DatasetError(where(path, line) + "column " + std::to_string(column + 1) + " ('" + text + "') is not a number");
  }
  if (!std::isfinite(value)) {
    throw DatasetError(where(path, line) + "column " + std::to_string(column + 1) + " is " + text +
                       " (a mocap dropout written as NaN?); remove the row or split the file");
  }
  return value;
}

// Stamps from 0 to 9e18 ns (year 2255): differences and spline end times then stay in int64.
constexpr std::int64_t kLatestStamp_ns = 9'000'000'000'000'000'000;
void check_stamp(const std::string& path, std::size_t line, const std::string& text, std::int64_t time_ns) {
  if (time_ns < 0) throw DatasetError(where(path, line) + "time stamp " + text + " is negative");
  if (time_ns > kLatestStamp_ns) throw DatasetError(where(path, line) + "time stamp " + text + " is past the year 2255");
}

struct Row {
  spline::PoseStamp pose;
  StateExtras extras;
  std::size_t line = 0;
};

}  // namespace

const char* format_name(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::Auto:
      return "auto";
    case TrajectoryFormat::Tum:
      return "TUM";
    case TrajectoryFormat::Euroc:
      return "EuRoC";
  }
  return "?";
}

// Opens `path` for reading, refusing what is not a file of records (a directory, a device).
std::ifstream open_records(const std::string& path, const std::string& what) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (error) throw DatasetError("cannot open " + what + " " + path + ": " + error.message());
  if (std::filesystem::is_directory(status)) throw DatasetError(what + " " + path + " is a directory, not a file");
  if (!std::filesystem::is_regular_file(status) && status.type() != std::filesystem::file_type::fifo) {
    throw DatasetError(what + " " + path + " is a device or socket, not a file of records");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DatasetError("cannot open " + what + " " + path + ": " + std::strerror(errno));
  return in;
}

Trajectory read_trajectory(const std::string& path, const TrajectoryReadOptions& options) {
  std::ifstream in = open_records(path, "trajectory");
  return read_trajectory(in, path, options);
}

namespace {

// One pose row: stamp, position, unit quaternion (renormalized within the tolerance) and, on
// a full EuRoC ground-truth row, velocity and biases (`have_extras` false when a row lacks them).
Row parse_trajectory_row(const std::vector<std::string>& fields, const std::string& path, std::size_t line_number, bool euroc,
                         const TrajectoryReadOptions& options, TrajectoryReport& report, bool& have_extras) {
  Row row;
  row.line = line_number;
  const bool stamp_ok = euroc ? parse_int64(fields[0], row.pose.time_ns) : seconds_to_ns(fields[0], row.pose.time_ns);
  if (!stamp_ok) {
    throw DatasetError(where(path, line_number) + "time stamp '" + fields[0] + "' is not " +
                       (euroc ? "an integer number of nanoseconds" : "a decimal number of seconds"));
  }
  check_stamp(path, line_number, fields[0], row.pose.time_ns);
  double v[7];
  for (std::size_t k = 0; k < 7; ++k) v[k] = parse_number(path, line_number, fields[k + 1], k + 1);
  row.pose.position_m = Eigen::Vector3d(v[0], v[1], v[2]);
  Eigen::Quaterniond q = euroc ? Eigen::Quaterniond(v[3], v[4], v[5], v[6]) : Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
  const double norm = q.norm();
  if (std::fabs(norm - 1) > options.unit_tolerance) {
    throw DatasetError(where(path, line_number) + "quaternion norm " + number(norm) + " is not 1 (tolerance " +
                       number(options.unit_tolerance) + "; " + (euroc ? "EuRoC order is w x y z" : "TUM order is x y z w") + ")");
  }
  if (std::fabs(norm - 1) > 1e-6) ++report.renormalized;  // beyond the rounding of printed values
  row.pose.orientation = q.normalized();
  if (euroc && fields.size() >= 17) {
    double e[9];
    for (std::size_t k = 0; k < 9; ++k) e[k] = parse_number(path, line_number, fields[k + 8], k + 8);
    row.extras.velocity_m_s = Eigen::Vector3d(e[0], e[1], e[2]);
    row.extras.gyro_bias_rad_s = Eigen::Vector3d(e[3], e[4], e[5]);
    row.extras.accel_bias_m_s2 = Eigen::Vector3d(e[6], e[7], e[8]);
  } else {
    have_extras = false;
  }
  return row;
}

// Sorted rows to poses: a repeated stamp keeps its first row, an exactly repeated pose is kept
// and counted.
void keep_distinct_poses(const std::vector<Row>& rows, bool have_extras, Trajectory& trajectory) {
  TrajectoryReport& report = trajectory.report;
  for (const Row& row : rows) {
    if (!trajectory.poses.empty()) {
      const spline::PoseStamp& last = trajectory.poses.back();
      const bool same_pose = row.pose.position_m == last.position_m && row.pose.orientation.coeffs() == last.orientation.coeffs();
      if (row.pose.time_ns == last.time_ns) {
        ++report.duplicates_dropped;
        if (!same_pose) ++report.conflicting_duplicates;
        continue;
      }
      if (same_pose) ++report.held_poses;
    }
    trajectory.poses.push_back(row.pose);
    if (have_extras) trajectory.extras.push_back(row.extras);
  }
  if (report.duplicates_dropped > 0) {
    report.notes.push_back(std::to_string(report.duplicates_dropped) + " rows repeated a time stamp (" +
                           std::to_string(report.conflicting_duplicates) + " with a different pose); the first was kept");
  }
  if (report.held_poses > 0) {
    report.notes.push_back(std::to_string(report.held_poses) +
                           " rows repeat the previous pose exactly (a held mocap sample, or a body at rest); kept");
  }
}

// The poses' spacing: median period, gaps over gap_factor x the median, and the longest, which
// must stay within max_gap_s.
void measure_spacing(Trajectory& trajectory, const std::string& path, const TrajectoryReadOptions& options) {
  TrajectoryReport& report = trajectory.report;
  std::vector<std::int64_t> steps(trajectory.poses.size() - 1);
  for (std::size_t k = 1; k < trajectory.poses.size(); ++k) steps[k - 1] = trajectory.poses[k].time_ns - trajectory.poses[k - 1].time_ns;
  std::vector<std::int64_t> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const std::int64_t median = sorted[sorted.size() / 2];
  report.median_period_s = static_cast<double>(median) * 1e-9;
  report.duration_s = static_cast<double>(trajectory.poses.back().time_ns - trajectory.poses.front().time_ns) * 1e-9;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const double step_s = static_cast<double>(steps[k]) * 1e-9;
    if (static_cast<double>(steps[k]) > options.gap_factor * static_cast<double>(median)) ++report.gaps;
    if (step_s > report.longest_gap_s) {
      report.longest_gap_s = step_s;
      report.longest_gap_start_ns = trajectory.poses[k].time_ns;
    }
  }
  if (report.gaps > 0) {
    report.notes.push_back(std::to_string(report.gaps) + " gaps (steps over " + number(options.gap_factor) +
                           " x the median period), the longest " + number(report.longest_gap_s) + " s; the spline bridges them");
  }
  if (report.longest_gap_s > options.max_gap_s) {
    throw DatasetError(path + ": a gap of " + number(report.longest_gap_s) +
                       " s without poses after t = " + std::to_string(report.longest_gap_start_ns) + " ns is longer than the limit " +
                       number(options.max_gap_s) + " s (--max-gap); split the trajectory or raise the limit");
  }
}

}  // namespace

Trajectory read_trajectory(std::istream& in, const std::string& path, const TrajectoryReadOptions& options) {
  Trajectory trajectory;
  TrajectoryReport& report = trajectory.report;
  report.format = options.format;
  std::vector<Row> rows;
  bool have_extras = true;
  text::LineReader lines(in, path);
  std::string_view view;
  for (;;) {
    try {
      if (!lines.next_data_line(view)) break;
    } catch (const text::TextError& error) {
      throw DatasetError(error.what());
    }
    const std::string line(view);
    const std::size_t line_number = static_cast<std::size_t>(lines.line_number());
    if (report.format == TrajectoryFormat::Auto) {
      report.format = line.find(',') != std::string::npos ? TrajectoryFormat::Euroc : TrajectoryFormat::Tum;
    }
    const bool euroc = report.format == TrajectoryFormat::Euroc;
    const std::vector<std::string> fields = split_fields(line, euroc);
    if (fields.size() < 8) {
      throw DatasetError(where(path, line_number) + "expected at least 8 " + (euroc ? "comma-separated" : "space-separated") + " fields (" +
                         (euroc ? "EuRoC: ns, p xyz, q wxyz" : "TUM: t tx ty tz qx qy qz qw") + "), got " + std::to_string(fields.size()));
    }
    const Row row = parse_trajectory_row(fields, path, line_number, euroc, options, report, have_extras);
    if (!rows.empty() && row.pose.time_ns < rows.back().pose.time_ns) ++report.out_of_order;
    rows.push_back(row);
  }
  report.rows = rows.size();
  report.torn_lines = static_cast<std::size_t>(lines.torn_lines());
  if (report.torn_lines > 0) report.notes.push_back(lines.torn_note());
  if (rows.size() < options.min_poses) {
    throw DatasetError(path + ": " + std::to_string(rows.size()) + " poses; a spline needs at least " + std::to_string(options.min_poses));
  }
  if (report.out_of_order > 0) {
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.pose.time_ns < b.pose.time_ns; });
    report.notes.push_back(std::to_string(report.out_of_order) + " rows had a time stamp earlier than the row before; sorted by time");
  }
  keep_distinct_poses(rows, have_extras, trajectory);
  if (trajectory.poses.size() < options.min_poses) {
    throw DatasetError(path + ": " + std::to_string(trajectory.poses.size()) + " distinct poses; a spline needs at least " +
                       std::to_string(options.min_poses));
  }
  measure_spacing(trajectory, path, options);
  if (report.renormalized > 0) {
    report.notes.push_back(std::to_string(report.renormalized) + " quaternions were normalized (norm off 1 by less than " +
                           number(options.unit_tolerance) + ")");
  }
  return trajectory;
}

std::vector<ImuRow> read_euroc_imu(const std::string& path, std::vector<std::string>* notes) {
  std::ifstream in = open_records(path, "IMU file");
  return read_euroc_imu(in, path, notes);
}

std::vector<ImuRow> read_euroc_imu(std::istream& in, const std::string& path, std::vector<std::string>* notes) {
  std::vector<ImuRow> rows;
  EurocImuReader reader(in, path);
  ImuRow row;
  while (reader.next(row)) rows.push_back(row);
  if (notes != nullptr && reader.torn_lines() > 0) notes->push_back(reader.torn_note());
  if (rows.size() < 2) throw DatasetError(path + ": fewer than 2 IMU samples");
  return rows;
}

EurocImuReader::EurocImuReader(std::istream& in, std::string name) : lines_(std::make_unique<text::LineReader>(in, std::move(name))) {}
EurocImuReader::~EurocImuReader() = default;
std::uint64_t EurocImuReader::line_number() const { return lines_->line_number(); }
std::uint64_t EurocImuReader::torn_lines() const { return lines_->torn_lines(); }
std::string EurocImuReader::torn_note() const { return lines_->torn_note(); }

bool EurocImuReader::next(ImuRow& row, bool values) {
  text::LineReader& lines = *lines_;
  std::string_view line;
  try {
    if (!lines.next_data_line(line)) return false;
  } catch (const text::TextError& error) {
    throw DatasetError(error.what());
  }
  // Fields separated by commas and/or blanks (EuRoC writes commas; hand-made files vary),
  // found with a table lookup per character (this loop is most of reading a large file).
  static constexpr std::array<bool, 256> kSeparator = [] {
    std::array<bool, 256> table{};
    table[static_cast<unsigned char>(',')] = table[static_cast<unsigned char>(' ')] = table[static_cast<unsigned char>('\t')] = true;
    return table;
  }();
  std::array<std::string_view, 7> fields{};
  std::size_t count = 0;
  const char* p = line.data();
  const char* const line_end = p + line.size();
  for (;;) {
    while (p != line_end && kSeparator[static_cast<unsigned char>(*p)]) ++p;
    if (p == line_end) break;
    const char* const start = p;
    if (count >= 1 && count <= decimals_.size()) {  // a value: read as decimal digits on the way
      text::DecimalText& decimal = decimals_[count - 1];
      decimal = text::parse_decimal_prefix(p, line_end);
      if (p != line_end && !kSeparator[static_cast<unsigned char>(*p)]) decimal = {};  // more follows: not plain decimal
    }
    while (p != line_end && !kSeparator[static_cast<unsigned char>(*p)]) ++p;
    if (count < fields.size()) fields[count] = std::string_view(start, static_cast<std::size_t>(p - start));
    ++count;
  }
  if (count != 7) {
    throw DatasetError(lines.where() + "expected 7 fields (EuRoC imu0: timestamp ns, 3 gyro rad/s, 3 accel m/s^2), got " +
                       std::to_string(count));
  }
  const std::string_view stamp = fields[0];
  const auto [stamp_end, stamp_error] = std::from_chars(stamp.data(), stamp.data() + stamp.size(), row.time_ns);
  if (stamp_error != std::errc() || stamp_end != stamp.data() + stamp.size()) {
    throw DatasetError(lines.where() + "time stamp '" + std::string(stamp) + "' is not an integer number of nanoseconds");
  }
  if (row.time_ns < 0 || row.time_ns > kLatestStamp_ns) {
    check_stamp(lines.name(), static_cast<std::size_t>(lines.line_number()), std::string(stamp), row.time_ns);
  }
  if (have_last_ && row.time_ns == last_ns_) throw DatasetError(lines.where() + "duplicate timestamp " + std::string(stamp));
  if (have_last_ && row.time_ns < last_ns_) {
    throw DatasetError(lines.where() + "timestamp " + std::string(stamp) + " goes back in time (previous " + std::to_string(last_ns_) +
                       ")");
  }
  have_last_ = true;
  last_ns_ = row.time_ns;
  double v[6];
  for (std::size_t k = 0; k < 6; ++k) {
    std::string_view text = fields[k + 1];
    texts_[k] = text;
    if (!values && decimals_[k].exact) {
      v[k] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (const std::optional<double> exact = text::exact_double(decimals_[k])) {  // most values: no second parse
      v[k] = *exact;
      continue;
    }
    if (text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);  // printf("%+f")
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v[k]);
    if (error != std::errc() || end != text.data() + text.size()) {
      throw DatasetError(lines.where() + "column " + std::to_string(k + 2) + ": not a number: '" + std::string(fields[k + 1]) + "'");
    }
    if (!std::isfinite(v[k])) {
      throw DatasetError(lines.where() + "column " + std::to_string(k + 2) + ": value is not finite: '" + std::string(fields[k + 1]) + "'");
    }
  }
  row.gyro_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
  row.accel_m_s2 = Eigen::Vector3d(v[3], v[4], v[5]);
  return true;
}

std::string TimeGaps::describe() const {
  return std::to_string(count) + (count == 1 ? " gap" : " gaps") + " over " + number(factor) + " median periods (" +
         number(median_period_s) + " s), the longest " + number(longest_s) + " s at t = " + std::to_string(longest_start_ns) + " ns";
}

TimeGaps find_time_gaps(std::span<const ImuRow> rows, double gap_factor) {
  TimeGaps gaps;
  gaps.factor = gap_factor;
  if (rows.size() < 2) return gaps;
  std::vector<std::int64_t> steps(rows.size() - 1);
  for (std::size_t k = 1; k < rows.size(); ++k) steps[k - 1] = rows[k].time_ns - rows[k - 1].time_ns;
  std::vector<std::int64_t> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = static_cast<double>(sorted[sorted.size() / 2]);
  gaps.median_period_s = median * 1e-9;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const double step = static_cast<double>(steps[k]);
    if (step <= gap_factor * median) continue;
    ++gaps.count;
    if (step * 1e-9 > gaps.longest_s) {
      gaps.longest_s = step * 1e-9;
      gaps.longest_start_ns = rows[k].time_ns;
    }
  }
  return gaps;
}

namespace {
void check_inside(const Trajectory& trajectory, std::int64_t time_ns) {
  const auto& poses = trajectory.poses;
  if (poses.empty() || time_ns < poses.front().time_ns || time_ns > poses.back().time_ns) {
    throw DatasetError("time " + std::to_string(time_ns) + " ns is outside the trajectory");
  }
}

// Index k with poses[k].time <= t < poses[k+1].time, and the fraction; t must be inside.
std::pair<std::size_t, double> bracket(const Trajectory& trajectory, std::int64_t time_ns) {
  check_inside(trajectory, time_ns);
  const auto& poses = trajectory.poses;
  auto after =
      std::upper_bound(poses.begin(), poses.end(), time_ns, [](std::int64_t t, const spline::PoseStamp& p) { return t < p.time_ns; });
  if (after == poses.end()) return {poses.size() - 1, 0.0};
  const auto k = static_cast<std::size_t>(after - poses.begin()) - 1;
  const double f = static_cast<double>(time_ns - poses[k].time_ns) / static_cast<double>(poses[k + 1].time_ns - poses[k].time_ns);
  return {k, f};
}
}  // namespace

spline::PoseStamp interpolate_pose(const Trajectory& trajectory, std::int64_t time_ns) {
  check_inside(trajectory, time_ns);
  return spline::interpolate_pose(trajectory.poses, time_ns);
}

StateExtras interpolate_extras(const Trajectory& trajectory, std::int64_t time_ns) {
  if (trajectory.extras.empty()) return {};
  const auto [k, f] = bracket(trajectory, time_ns);
  const auto& extras = trajectory.extras;
  if (k + 1 >= extras.size()) return extras[k];
  StateExtras e;
  e.velocity_m_s = (1 - f) * extras[k].velocity_m_s + f * extras[k + 1].velocity_m_s;
  e.gyro_bias_rad_s = (1 - f) * extras[k].gyro_bias_rad_s + f * extras[k + 1].gyro_bias_rad_s;
  e.accel_bias_m_s2 = (1 - f) * extras[k].accel_bias_m_s2 + f * extras[k + 1].accel_bias_m_s2;
  return e;
}

}  // namespace vimu::host::trajectory
