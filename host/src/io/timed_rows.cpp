#include "timed_rows.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

namespace vimu::host::io {

void TimedRows::add(std::uint64_t line, std::int64_t time_ns, const std::vector<std::int64_t>& values) {
  if (have_last_) {
    if (time_ns == last_time_ns_) throw InputError(where(path_, line) + fmt::format("duplicate timestamp {}", time_ns));
    if (time_ns < last_time_ns_) {
      throw InputError(where(path_, line) + fmt::format("timestamp {} goes back in time (previous {})", time_ns, last_time_ns_));
    }
  } else {
    first_time_ns_ = time_ns;
  }
  last_time_ns_ = time_ns;
  have_last_ = true;
  if (period_ns_ == 0) {
    pending_.push_back({line, time_ns, values});
    if (pending_.size() >= 201) settle_rate();
    return;
  }
  accept({line, time_ns, values});
}

void TimedRows::finish() {
  if (period_ns_ == 0 && !pending_.empty()) settle_rate();
  while (!held_.empty()) resolve();
  if (gaps_ > kListedGaps) {
    info_.notes.push_back(fmt::format("{}: {} gaps in all (the first {} named above): series split at each", path_, gaps_, kListedGaps));
  }
}

void TimedRows::settle_rate() {
  if (options_.rate_hz > 0) {
    period_ns_ = 1e9 / options_.rate_hz;
  } else {
    if (pending_.size() < 3) throw InputError(path_ + ": too few samples to find the sample rate (pass --rate)");
    std::vector<double> steps;
    for (std::size_t i = 1; i < pending_.size(); ++i) steps.push_back(static_cast<double>(pending_[i].time_ns - pending_[i - 1].time_ns));
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
    const double median = steps[steps.size() / 2];
    // The mean of the steps near the median: timestamps rounded to a coarser tick (300 Hz in
    // whole ms: 3, 3, 4) still give the rate.
    double sum = 0;
    std::size_t count = 0;
    for (double step : steps) {
      if (step * options_.gap_factor < median || step > options_.gap_factor * median) continue;
      sum += step;
      ++count;
    }
    period_ns_ = sum / static_cast<double>(count);
  }
  info_.rate_hz = 1e9 / period_ns_;
  std::vector<Row> rows = std::move(pending_);
  pending_.clear();
  for (Row& row : rows) accept(std::move(row));
}

// A step longer than gap_factor periods (a gap, or a slower rate) or shorter than 1 / gap_factor
// of one (a faster rate; a lone short step is timestamp jitter).
bool TimedRows::unlike_period(double step_ns) const {
  return step_ns > options_.gap_factor * period_ns_ || step_ns * options_.gap_factor < period_ns_;
}

void TimedRows::accept(Row row) {
  if (!held_.empty()) {
    hold(std::move(row));
    return;
  }
  if (have_emitted_ && unlike_period(static_cast<double>(row.time_ns - last_emitted_ns_))) {
    odd_step_ns_ = static_cast<double>(row.time_ns - last_emitted_ns_);
    held_.push_back(std::move(row));
    return;
  }
  emit(row);
}

// Steps like the odd one that go on make a new rate; a step of the period ends the doubt.
void TimedRows::hold(Row row) {
  const double step = static_cast<double>(row.time_ns - held_.back().time_ns);
  held_.push_back(std::move(row));
  if (std::fabs(step / odd_step_ns_ - 1) > 0.05 || !unlike_period(step)) {
    resolve();
    return;
  }
  if (held_.size() < kRateChangeSteps) return;
  const Row& first = held_.front();
  const double seconds_in = static_cast<double>(first.time_ns - first_time_ns_) * 1e-9;
  if (info_.samples <= 1 && options_.rate_hz > 0) {
    throw InputError(where(path_, first.line) + fmt::format("the timestamps step {:.6g} ms, not the period of --rate {:.6g} Hz "
                                                            "({:.6g} ms)",
                                                            odd_step_ns_ * 1e-6, 1e9 / period_ns_, period_ns_ * 1e-6));
  }
  throw InputError(where(path_, first.line) +
                   fmt::format("the sample rate changes here ({:.3f} s into the record, timestamp {}) from {:.6g} Hz to "
                               "{:.6g} Hz: one Allan deviation cannot mix two rates; analyse the parts apart (split the file "
                               "at this line)",
                               seconds_in, first.time_ns, 1e9 / period_ns_, 1e9 / odd_step_ns_));
}

// The odd step was a gap (or jitter): handled as one, and the rows after it taken anew.
void TimedRows::resolve() {
  std::vector<Row> rows = std::move(held_);
  held_.clear();
  check_gap(rows.front());
  emit(rows.front());
  for (std::size_t i = 1; i < rows.size(); ++i) accept(std::move(rows[i]));
}

void TimedRows::check_gap(const Row& row) {
  const double step = static_cast<double>(row.time_ns - last_emitted_ns_);
  if (step <= options_.gap_factor * period_ns_) return;
  const double missing = step / period_ns_ - 1;
  if (options_.gaps == GapPolicy::Refuse) {
    throw InputError(where(path_, row.line) + fmt::format("gap of {:.6f} s (about {} samples missing); pass --gaps split to "
                                                          "analyse the pieces separately",
                                                          step * 1e-9, std::llround(missing)));
  }
  ++info_.segments;
  block_steps_ = 0;  // the step across a gap is no sample period
  block_sum_ns_ = 0;
  after_gap_ = true;
  if (++gaps_ <= kListedGaps)
    info_.notes.push_back(where(path_, row.line) + fmt::format("gap of {:.6f} s: series split here", step * 1e-9));
  on_segment_start_();
}

// Steps of the period on average over each block of kRateBlock rows (2 %: far beyond any
// clock's drift): a rate that changes by less than gap_factor shows here.
void TimedRows::check_mean_step(const Row& row) {
  if (!have_emitted_ || after_gap_) {
    after_gap_ = false;
    return;
  }
  if (block_steps_ == 0) block_first_line_ = row.line;
  block_sum_ns_ += static_cast<double>(row.time_ns - last_emitted_ns_);
  if (++block_steps_ < kRateBlock) return;
  const double mean = block_sum_ns_ / static_cast<double>(block_steps_);
  block_steps_ = 0;
  block_sum_ns_ = 0;
  if (std::fabs(mean / period_ns_ - 1) <= 0.02) return;
  throw InputError(where(path_, block_first_line_) +
                   fmt::format("the timestamps step {:.6g} ms on average over lines {}-{}, not the period {:.6g} ms ({:.6g} Hz){}: "
                               "the sample rate changes; analyse the parts apart",
                               mean * 1e-6, block_first_line_, row.line, period_ns_ * 1e-6, 1e9 / period_ns_,
                               options_.rate_hz > 0 ? " of --rate" : " of the first rows"));
}

void TimedRows::emit(const Row& row) {
  check_mean_step(row);
  last_emitted_ns_ = row.time_ns;
  have_emitted_ = true;
  ++info_.samples;
  on_sample_(info_, row.time_ns, row.values);
}

}  // namespace vimu::host::io
