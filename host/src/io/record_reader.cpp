#include "vimu/host/io/record_reader.hpp"

#include <algorithm>
#include <charconv>
#include <string_view>
#include <cmath>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/core.h>

#include "vimu/host/text/decimal_text.hpp"
#include "text_quantizer.hpp"
#include "timed_rows.hpp"
#include "vimu/host/io/input_file.hpp"
#include "vimu/host/bus_decoder.hpp"
#include "vimu/host/text/line_reader.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"

namespace vimu::host::io {

using host::text::decimal_in_units;
using host::text::DecimalText;
namespace {

constexpr double kPi = 3.14159265358979323846;

// Fields separated by commas, blanks or tabs, as views into `line` (no allocation per line).
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    const bool separator = i == line.size() || line[i] == ',' || line[i] == ' ' || line[i] == '\t' || line[i] == '\r';
    if (!separator) continue;
    if (i > start) fields.push_back(line.substr(start, i - start));
    start = i + 1;
  }
}

std::size_t count_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  split_fields(line, fields);
  return fields.size();
}

double parse_double(std::string_view text, const std::string& path, std::uint64_t line) {
  double value = 0;
  // from_chars takes no '+' sign; printf("%+f") and others write one.
  const std::string_view number = text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+' ? text.substr(1) : text;
  const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), value);
  if (error != std::errc() || end != number.data() + number.size()) {
    // from_chars rejects "nan"/"inf" spelled differently from strtod; classify for the message.
    const std::string copy(text);
    char* strtod_end = nullptr;
    const double fallback = std::strtod(copy.c_str(), &strtod_end);
    if (strtod_end != copy.c_str() && *strtod_end == '\0' && !std::isfinite(fallback)) {
      throw InputError(where(path, line) + "value is not finite: '" + copy + "'");
    }
    throw InputError(where(path, line) + "not a number: '" + copy + "'");
  }
  if (!std::isfinite(value)) throw InputError(where(path, line) + "value is not finite: '" + std::string(text) + "'");
  return value;
}

// The next line through the shared reader (blank and '#' lines skipped, a torn last line
// counted, not returned), split into fields; its errors as InputError.
template <typename Progress>
bool next_data_line(host::text::LineReader& reader, std::vector<std::string_view>& fields, Progress&& progress) {
  std::string_view line;
  try {
    if (!reader.next_data_line(line)) return false;
  } catch (const host::text::TextError& error) {
    throw InputError(error.what());
  }
  progress();
  split_fields(line, fields);
  return true;
}

// The next line through the shared reader, its errors as InputError.
bool read_line(host::text::LineReader& reader, std::string_view& line) {
  try {
    return reader.next_line(line);
  } catch (const host::text::TextError& error) {
    throw InputError(error.what());
  }
}

// The resolution of wire integers: a sensor's LSB written through the 32-bit wire lands on a
// grid of that step to within a unit or two of rounding (the 16-bit wire exactly). Found from
// the first samples' steps; 0 when the values are not on a grid of at least 16 units.
double integer_grid_step(std::vector<std::int64_t> steps) {
  constexpr double kJitter = 3;
  std::int64_t smallest = 0;
  for (std::int64_t step : steps) {
    if (step > 0 && (smallest == 0 || step < smallest)) smallest = step;
  }
  if (smallest < 16) return 0;
  // Refine the step from all of them (the smallest alone is off by the jitter).
  double total = 0, count = 0;
  for (std::int64_t step : steps) {
    const double multiple = std::round(static_cast<double>(step) / static_cast<double>(smallest));
    if (multiple > 0) {
      total += static_cast<double>(step);
      count += multiple;
    }
  }
  const double grid = total / count;
  for (std::int64_t step : steps) {
    const double multiple = std::round(static_cast<double>(step) / grid);
    if (std::fabs(static_cast<double>(step) - multiple * grid) > kJitter * std::max(1.0, std::sqrt(multiple))) return 0;
  }
  return grid;
}

std::string detect_format(const std::string& path) {
  InputFile file(path);
  host::text::LineReader reader(file.stream(), path);
  std::string_view line;
  while (read_line(reader, line)) {
    if (line.empty()) continue;
    if (line.rfind("#timestamp", 0) == 0) return "euroc";
    if (line[0] == '(') return "candump";
    if (line.size() > 4 && line[3] == '#') return "candump";
    if (line[0] == '#') continue;
    return count_fields(line) == 7 ? "euroc" : "columns";
  }
  return "columns";
}

// What a format's reader fills: the record's description, through the caller's callbacks. One
// member function per format.
struct ReadTarget {
  const std::string& path;
  const ReadOptions& options;
  SeriesInfo& info;
  const SampleCallback& on_sample;
  const std::function<void()>& on_segment_start;

  template <typename Progress>
  void read_euroc(std::istream& in, std::uint64_t& line_number, Progress& progress) const;
  template <typename Progress>
  void read_columns(std::istream& in, std::uint64_t& line_number, Progress& progress) const;
  template <typename Progress>
  void read_candump(std::istream& in, std::uint64_t& line_number, Progress& progress) const;
};

// A EuRoC imu0/data.csv: time, gyro, accel; values quantized from their text.
template <typename Progress>
void ReadTarget::read_euroc(std::istream& in, std::uint64_t& line_number, Progress& progress) const {
  for (const char* name : {"gyro_x", "gyro_y", "gyro_z"}) info.channels.push_back({name, "rad/s", true, 0.0, 0.0, ""});
  for (const char* name : {"accel_x", "accel_y", "accel_z"}) info.channels.push_back({name, "m/s^2", false, 0.0, 0.0, ""});
  TimedRows rows(path, options, info, on_sample, on_segment_start);
  TextQuantizer quantizer(path, info.channels, [&](std::uint64_t line_at, std::int64_t time_ns, const std::vector<std::int64_t>& v) {
    rows.add(line_at, time_ns, v);
  });
  std::vector<double> values(6);
  std::vector<DecimalText> texts(6);
  host::trajectory::EurocImuReader reader(in, path);
  host::trajectory::ImuRow row;
  for (;;) {
    try {
      if (!reader.next(row, quantizer.needs_values())) break;
    } catch (const host::trajectory::DatasetError& error) {
      throw InputError(error.what());
    }
    line_number = reader.line_number();
    progress();
    for (std::size_t i = 0; i < 3; ++i) {
      values[i] = row.gyro_rad_s[static_cast<Eigen::Index>(i)];
      values[i + 3] = row.accel_m_s2[static_cast<Eigen::Index>(i)];
    }
    for (std::size_t i = 0; i < 6; ++i) texts[i] = reader.value_decimals()[i];
    quantizer.add(line_number, row.time_ns, values, texts);
  }
  if (reader.torn_lines() > 0) info.notes.push_back(reader.torn_note());
  quantizer.finish();
  rows.finish();
}

// Plain numeric columns at a given rate (--columns, --rate, --unit).
template <typename Progress>
void ReadTarget::read_columns(std::istream& in, std::uint64_t& line_number, Progress& progress) const {
  if (options.columns.empty() || options.rate_hz <= 0) {
    throw InputError(path + ": plain columns need --columns and --rate");
  }
  double unit_factor = 1.0;
  std::string unit = options.unit;
  if (unit == "deg/s") {
    unit_factor = kPi / 180;
    unit = "rad/s";
  } else if (unit == "g") {
    unit_factor = 9.80665;
    unit = "m/s^2";
  } else if (unit != "rad/s" && unit != "m/s^2" && unit != "1") {
    throw InputError("unknown unit '" + options.unit + "' (rad/s, deg/s, m/s^2, g or 1)");
  }
  for (int column : options.columns) {
    info.channels.push_back({"column_" + std::to_string(column), unit, unit == "rad/s", 0.0, 0.0, ""});
  }
  info.rate_hz = options.rate_hz;
  TextQuantizer quantizer(
      path, info.channels,
      [&](std::uint64_t, std::int64_t, const std::vector<std::int64_t>& v) {
        const auto time_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(info.samples) * 1e9 / info.rate_hz));
        ++info.samples;
        on_sample(info, time_ns, v);
      },
      unit_factor);
  std::vector<double> values(options.columns.size());
  std::vector<DecimalText> texts(options.columns.size());
  const int needed = *std::max_element(options.columns.begin(), options.columns.end()) + 1;
  std::vector<std::string_view> fields;
  host::text::LineReader reader(in, path);
  while (next_data_line(reader, fields, progress)) {
    line_number = reader.line_number();
    if (static_cast<int>(fields.size()) < needed) {
      throw InputError(reader.where() + "expected at least " + std::to_string(needed) + " columns, found " + std::to_string(fields.size()));
    }
    for (std::size_t i = 0; i < options.columns.size(); ++i) {
      const std::string_view field = fields[static_cast<std::size_t>(options.columns[i])];
      values[i] = parse_double(field, path, line_number) * unit_factor;
      texts[i] = host::text::parse_decimal(field);
    }
    quantizer.add(line_number, 0, values, texts);
  }
  if (reader.torn_lines() > 0) info.notes.push_back(reader.torn_note());
  quantizer.finish();
}

// Decoded vimu samples into the series: the channels' scale from the first INFO, a gap in the
// sample counter split (or refused), the first steps kept for the record's LSB.
class CandumpSamples {
 public:
  explicit CandumpSamples(const ReadTarget& target) : target_(target) {}

  void add(const host::DecodedSample& sample, const host::BusDecoder& decoder) {
    SeriesInfo& info = target_.info;
    if (!have_scale_) {
      const protocol::DeviceInfo& device = *decoder.info(sample.node);
      const double gyro = host::gyro_full_scale_rad_s(device) / 2147483648.0;
      const double accel = host::accel_full_scale_m_s2(device) / 2147483648.0;
      for (const char* name : {"gyro_x", "gyro_y", "gyro_z"}) info.channels.push_back({name, "rad/s", true, gyro, 0.0, ""});
      for (const char* name : {"accel_x", "accel_y", "accel_z"}) info.channels.push_back({name, "m/s^2", false, accel, 0.0, ""});
      info.rate_hz = target_.options.rate_hz > 0 ? target_.options.rate_hz : device.output_rate_hz;
      counter_modulus_ = sample.resolution == host::WireResolution::Classic16 ? 256U : 0U;
      have_scale_ = true;
    }
    if (have_counter_ && sample.raw.counter != expected_counter_) {
      const std::string context = target_.path + ": sample counter " + std::to_string(sample.raw.counter) + " where " +
                                  std::to_string(expected_counter_) + " was expected";
      if (target_.options.gaps == GapPolicy::Refuse) throw InputError(context + " (samples lost); pass --gaps split");
      ++info.segments;
      info.notes.push_back(context + ": series split here");
      target_.on_segment_start();
    }
    have_counter_ = true;
    expected_counter_ = counter_modulus_ != 0 ? (sample.raw.counter + 1) % counter_modulus_ : sample.raw.counter + 1;
    for (std::size_t i = 0; i < 3; ++i) {
      values_[i] = sample.raw.gyro_fs_q31[i];
      values_[i + 3] = sample.raw.accel_fs_q31[i];
    }
    if (info.samples > 0 && first_steps_[0].size() < kQuantumRows) {
      for (std::size_t c = 0; c < 6; ++c) first_steps_[c].push_back(std::llabs(values_[c] - previous_[c]));
    }
    previous_ = values_;
    ++info.samples;
    target_.on_sample(info, sample.sensor_time_ns, values_);
  }

  void set_lsb() {
    std::vector<Channel>& channels = target_.info.channels;
    for (std::size_t c = 0; c < channels.size(); ++c) channels[c].lsb = integer_grid_step(first_steps_[c]) * channels[c].scale;
  }

 private:
  const ReadTarget& target_;
  bool have_scale_ = false, have_counter_ = false;
  std::uint32_t expected_counter_ = 0, counter_modulus_ = 0;
  std::vector<std::int64_t> values_ = std::vector<std::int64_t>(6), previous_ = std::vector<std::int64_t>(6);
  std::vector<std::vector<std::int64_t>> first_steps_ = std::vector<std::vector<std::int64_t>>(6);
};

// A candump log of vimu frames: the raw wire integers are the estimator's input (exact), scaled by INFO.
template <typename Progress>
void ReadTarget::read_candump(std::istream& in, std::uint64_t& line_number, Progress& progress) const {
  CandumpSamples samples(*this);
  host::BusDecoder::Options decoder_options;
  decoder_options.node_mask = static_cast<std::uint16_t>(1U << options.node);
  host::BusDecoder decoder(decoder_options, [&](const host::DecodedSample& sample) { samples.add(sample, decoder); });
  if (!options.can_log.parse) throw InputError(path + ": no reader for CAN log lines given");
  CanLogLine parsed;
  std::uint64_t remote_frames = 0, error_frames = 0;
  host::text::LineReader reader(in, path, options.can_log.max_line_bytes);
  std::string_view text;
  while (read_line(reader, text)) {
    line_number = reader.line_number();
    progress();
    const std::string problem = options.can_log.parse(text, parsed);
    if (!problem.empty()) throw InputError(reader.where() + problem);
    if (parsed.kind == CanLogLine::Kind::Data) decoder.push(parsed.frame);
    remote_frames += parsed.kind == CanLogLine::Kind::Remote ? 1 : 0;
    error_frames += parsed.kind == CanLogLine::Kind::Error ? 1 : 0;
  }
  if (reader.torn_lines() > 0) info.notes.push_back(reader.torn_note());
  if (remote_frames + error_frames > 0) {
    info.notes.push_back(std::to_string(remote_frames) + " remote (RTR) and " + std::to_string(error_frames) +
                         " error frames counted, not decoded");
  }
  decoder.finish();
  samples.set_lsb();
  const auto node = static_cast<std::uint8_t>(options.node);
  if (decoder.samples_without_scale(node) > 0) {
    info.notes.push_back(std::to_string(decoder.samples_without_scale(node)) + " samples before the first INFO frame were skipped");
  }
}

}  // namespace

SeriesInfo read_series(const std::string& path, const ReadOptions& options, const SampleCallback& on_sample,
                       const std::function<void()>& on_segment_start, const std::function<void(double fraction)>& on_progress) {
  std::unique_ptr<InputFile> file;
  try {
    file = std::make_unique<InputFile>(path);
  } catch (const std::runtime_error& error) {
    throw InputError(error.what());
  }
  std::istream& in = file->stream();
  const std::string format = options.format == "auto" ? detect_format(path) : options.format;
  SeriesInfo info;
  std::string line;
  std::uint64_t line_number = 0;
  auto progress = [&] {
    if ((line_number & 0xFFFF) == 0) on_progress(file->fraction_read());
  };

  const ReadTarget target{path, options, info, on_sample, on_segment_start};
  if (format == "euroc") {
    target.read_euroc(in, line_number, progress);
  } else if (format == "columns") {
    target.read_columns(in, line_number, progress);
  } else if (format == "candump") {
    target.read_candump(in, line_number, progress);
  } else {
    throw InputError("unknown format '" + format + "' (auto, euroc, candump, columns)");
  }
  if (in.bad()) throw InputError("read error on " + path);
  if (file->damaged()) throw InputError(path + ": compressed data damaged or truncated (" + file->damage() + ")");
  if (info.samples < 3) throw InputError(path + ": fewer than 3 samples: nothing to analyse");
  if (std::all_of(info.channels.begin(), info.channels.end(), [](const Channel& c) { return !c.not_analysed.empty(); })) {
    throw InputError(path +
                     ": no channel changes: " + (info.channels.empty() ? std::string("no channels") : info.channels[0].not_analysed));
  }
  on_progress(1.0);
  return info;
}

}  // namespace vimu::host::io
