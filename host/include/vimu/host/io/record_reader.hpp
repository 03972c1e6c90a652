#pragma once
// Record readers (EuRoC imu0, plain columns, a CAN log of vimu frames): each turns a file,
// gzip-compressed or not, into channels of integers (the Allan estimator's input) with a scale
// to SI units, streaming with bounded memory. Bad input raises InputError naming the file, line
// and problem.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "vimu/protocol/can_frame.hpp"

namespace vimu::host::io {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Channel {
  std::string name;  // e.g. gyro_x
  std::string unit;  // rad/s, m/s^2, or the user's
  bool is_gyro = false;
  double scale = 1.0;        // SI value = offset + integer * scale
  double lsb = 0;            // the record's own resolution when its values sit on a grid (0: none found)
  std::string not_analysed;  // why this channel cannot be analysed (it does not change); empty: it can
  double offset = 0;         // text records: the channel's first value (integers are relative to it)
};

// Samples found to be outliers (host/motion/outlier_screen): their far channels enter every
// estimate as the median of the 7 samples around them.
struct OutlierReport {
  struct Listed {
    std::int64_t time_ns = 0;  // the record's timestamp
    std::size_t channel = 0;   // the channel furthest out
    double sigmas = 0;
  };
  static constexpr std::size_t kListed = 100;
  double threshold_sigmas = 0;
  std::uint64_t count = 0;
  std::vector<Listed> listed;  // the first kListed
};

struct SeriesInfo {
  std::vector<Channel> channels;
  double rate_hz = 0;
  std::uint64_t samples = 0;
  std::uint64_t segments = 1;      // > 1 when gaps split the series
  std::vector<std::string> notes;  // repairs made (reported to the user)
  OutlierReport outliers;
  std::int64_t first_time_ns = 0;  // the first sample's timestamp
  std::vector<double> peak_abs;    // per channel, the largest |value| in SI (from the pipeline)
};

enum class GapPolicy { Refuse, Split };

// One line of a CAN log as the caller's parser read it. This library reads no link format
// itself: the candump line format belongs to the drivers, which the caller links.
struct CanLogLine {
  enum class Kind { Data, Blank, Remote, Error };  // Blank: empty line or comment
  Kind kind = Kind::Blank;
  protocol::CanFrame frame;  // for Data
};
struct CanLogFormat {
  std::size_t max_line_bytes = 512;
  // Reads `line` into `out`; returns why the line is malformed, empty when it is not.
  std::function<std::string(std::string_view line, CanLogLine& out)> parse;
};

struct ReadOptions {
  std::string format = "auto";  // auto | euroc | candump | columns
  double rate_hz = 0;           // required for columns; checks / overrides others
  std::vector<int> columns;     // for columns: zero-based column indices
  std::string unit = "rad/s";   // for columns: rad/s, deg/s, m/s^2, g, or "1" (any series)
  GapPolicy gaps = GapPolicy::Refuse;
  double gap_factor = 1.5;  // a step longer than this many periods is a gap
  std::uint16_t node = 0;   // candump: which node
  CanLogFormat can_log;     // candump: how its lines are read (required for that format)
};

// Calls `on_sample(info, time_ns, values)` once per sample (one integer per channel; `info`
// has the channels' scales, resolution and the rate from the first sample on; time_ns the
// record's timestamp, the sensor time for candump, index / rate for columns) and
// `on_segment_start()` before each new segment after a gap. Cost O(1) per line; memory bounded
// by the longest line and a few hundred rows. Throws InputError.
using SampleCallback = std::function<void(const SeriesInfo& info, std::int64_t time_ns, const std::vector<std::int64_t>& values)>;
SeriesInfo read_series(const std::string& path, const ReadOptions& options, const SampleCallback& on_sample,
                       const std::function<void()>& on_segment_start, const std::function<void(double fraction)>& on_progress);

}  // namespace vimu::host::io
