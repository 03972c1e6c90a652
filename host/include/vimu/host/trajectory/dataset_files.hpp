#pragma once
// Readers for trajectory and IMU files: TUM (`t tx ty tz qx qy qz qw`, seconds) and EuRoC
// ground truth (`ns, p xyz, q wxyz[, v xyz, b_w xyz, b_a xyz]`), and EuRoC imu0 CSVs.
// Repairs that keep the data usable (duplicate stamps, rows out of order) are made and
// reported; anything a spline cannot rest on (NaN, a non-unit quaternion, too few poses, a
// gap longer than the limit) raises DatasetError naming the file, line and problem.
#include <array>
#include <cstdint>
#include <istream>
#include <memory>
#include <span>
#include <string_view>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/text/decimal_text.hpp"
#include "vimu/host/spline/spline_fit.hpp"

namespace vimu::host::text {
class LineReader;
}  // namespace vimu::host::text

namespace vimu::host::trajectory {

struct DatasetError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class TrajectoryFormat : std::uint8_t { Auto, Tum, Euroc };
const char* format_name(TrajectoryFormat format);

struct TrajectoryReadOptions {
  TrajectoryFormat format = TrajectoryFormat::Auto;
  double max_gap_s = 0.25;       // a longer step between poses is an error
  double gap_factor = 2.0;       // a step over this many median periods is reported as a gap
  double unit_tolerance = 1e-2;  // | |q| - 1 | above this is an error; below, q is normalized
  std::size_t min_poses = 10;
};

// Extra columns of a full EuRoC state row.
struct StateExtras {
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_m_s2 = Eigen::Vector3d::Zero();
};

struct TrajectoryReport {
  TrajectoryFormat format = TrajectoryFormat::Auto;
  std::size_t rows = 0;                    // data rows read
  std::size_t duplicates_dropped = 0;      // same stamp as a kept row (the first is kept)
  std::size_t conflicting_duplicates = 0;  // ... of which with a different pose
  std::size_t out_of_order = 0;            // rows whose stamp went backwards (sorted in)
  std::size_t held_poses = 0;              // rows repeating the previous pose exactly (kept)
  std::size_t gaps = 0;                    // steps over gap_factor median periods
  double longest_gap_s = 0;
  std::int64_t longest_gap_start_ns = 0;
  double median_period_s = 0;
  double duration_s = 0;
  std::size_t torn_lines = 0;      // a last line without newline (skipped, in notes)
  std::size_t renormalized = 0;    // quaternions off unit by more than 1e-6, normalized
  std::vector<std::string> notes;  // one line per repair, for the user
};

struct Trajectory {
  std::vector<spline::PoseStamp> poses;  // strictly increasing times
  std::vector<StateExtras> extras;       // same length as poses when the file had them, else empty
  TrajectoryReport report;
};

Trajectory read_trajectory(const std::string& path, const TrajectoryReadOptions& options);
// The same from a stream; `name` is used in messages.
Trajectory read_trajectory(std::istream& in, const std::string& name, const TrajectoryReadOptions& options);

// EuRoC imu0 data.csv: ns, w xyz (rad/s), a xyz (m/s^2). Times must increase strictly.
struct ImuRow {
  std::int64_t time_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
};
// `notes` (when given) gets one line per repair made (a torn last line skipped).
std::vector<ImuRow> read_euroc_imu(const std::string& path, std::vector<std::string>* notes = nullptr);
std::vector<ImuRow> read_euroc_imu(std::istream& in, const std::string& name, std::vector<std::string>* notes = nullptr);

// The one EuRoC imu0 reader, a row at a time in bounded memory (read_euroc_imu, vimu allan,
// the emulator's motion feed): 7 comma-separated fields, finite values, a time stamp that
// increases strictly; lines through text::LineReader (length limit, NUL, BOM, torn last line).
class EurocImuReader {
 public:
  EurocImuReader(std::istream& in, std::string name);
  ~EurocImuReader();
  EurocImuReader(const EurocImuReader&) = delete;
  EurocImuReader& operator=(const EurocImuReader&) = delete;
  // False at the end. Throws DatasetError "name:line: problem". With values = false, values
  // written as plain decimals (value_decimals) are checked but not made into doubles (row's
  // gyro and accel hold NaN there): for readers that keep the digits.
  bool next(ImuRow& row, bool values = true);
  // The six values of the row just read as written (w xyz, a xyz), for readers that keep
  // digits; and as the decimals they spell (text/decimal_text.hpp).
  const std::array<std::string_view, 6>& value_texts() const { return texts_; }
  const std::array<text::DecimalText, 6>& value_decimals() const { return decimals_; }
  std::uint64_t line_number() const;
  std::uint64_t torn_lines() const;
  std::string torn_note() const;  // empty when the last line was complete

 private:
  std::unique_ptr<text::LineReader> lines_;
  std::array<std::string_view, 6> texts_{};
  std::array<text::DecimalText, 6> decimals_{};
  bool have_last_ = false;
  std::int64_t last_ns_ = 0;
};

// Steps between samples longer than `gap_factor` median periods (a logger that stalled, a
// recording paused): integrators and fits must not bridge them without saying so.
struct TimeGaps {
  double factor = 2.0;
  double median_period_s = 0;
  std::size_t count = 0;
  double longest_s = 0;
  std::int64_t longest_start_ns = 0;
  std::string describe() const;  // "N gaps, the longest X s at t = T ns"
};
TimeGaps find_time_gaps(std::span<const ImuRow> rows, double gap_factor = 2.0);

// Linear interpolation of poses (slerp for orientation) and extras at a time inside them.
spline::PoseStamp interpolate_pose(const Trajectory& trajectory, std::int64_t time_ns);
StateExtras interpolate_extras(const Trajectory& trajectory, std::int64_t time_ns);

}  // namespace vimu::host::trajectory
