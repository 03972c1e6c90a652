#pragma once
// Timestamped rows into samples for `vimu allan`: checks their order, finds the rate from the
// first rows (or takes --rate), and tells a gap (one long step: refused, or the series split)
// from a change of sample rate (steps unlike the period that go on: refused with the line and
// time, since one Allan deviation cannot mix two rates). Holds at most 201 rows while the rate
// is found and kRateChangeSteps + 1 while a step is in doubt. Cost O(1) per row after that.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vimu/host/io/record_reader.hpp"

namespace vimu::host::io {

// "PATH:LINE: ", the start of every message about a line of a record.
inline std::string where(const std::string& path, std::uint64_t line) { return path + ":" + std::to_string(line) + ": "; }

class TimedRows {
 public:
  static constexpr std::size_t kRateChangeSteps = 8;  // like steps in a row that make a new rate
  static constexpr std::size_t kListedGaps = 20;      // gaps named one by one; the rest counted
  static constexpr std::size_t kRateBlock = 1000;     // steps whose mean must be the period

  TimedRows(const std::string& path, const ReadOptions& options, SeriesInfo& info, const SampleCallback& on_sample,
            const std::function<void()>& on_segment_start)
      : path_(path), options_(options), info_(info), on_sample_(on_sample), on_segment_start_(on_segment_start) {}

  // Throws InputError on a duplicate or backward timestamp, a refused gap or a rate change.
  void add(std::uint64_t line, std::int64_t time_ns, const std::vector<std::int64_t>& values);
  void finish();

 private:
  struct Row {
    std::uint64_t line;
    std::int64_t time_ns;
    std::vector<std::int64_t> values;
  };

  void settle_rate();
  void accept(Row row);
  void hold(Row row);
  void resolve();
  bool unlike_period(double step_ns) const;
  void check_gap(const Row& row);
  void check_mean_step(const Row& row);
  void emit(const Row& row);

  std::string path_;
  const ReadOptions& options_;
  SeriesInfo& info_;
  const SampleCallback& on_sample_;
  const std::function<void()>& on_segment_start_;
  std::vector<Row> pending_;  // before the rate is known
  std::vector<Row> held_;     // from a step unlike the period on, until it is understood
  double period_ns_ = 0;
  double odd_step_ns_ = 0;
  bool have_last_ = false, have_emitted_ = false, after_gap_ = false;
  std::int64_t last_time_ns_ = 0, last_emitted_ns_ = 0, first_time_ns_ = 0;
  std::uint64_t gaps_ = 0, block_steps_ = 0, block_first_line_ = 0;
  double block_sum_ns_ = 0;
};

}  // namespace vimu::host::io
