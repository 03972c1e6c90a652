#pragma once
// Decimal or binary text values to exact integers per channel, for the Allan estimator (the
// record reader's text formats). Holds the first kQuantumRows rows while it chooses the quanta;
// O(channels) per row after that.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "timed_rows.hpp"
#include "vimu/host/io/record_reader.hpp"
#include "vimu/host/text/decimal_text.hpp"

namespace vimu::host::io {

__extension__ typedef __int128 Int128;

// Text values become integers of a per-channel quantum chosen from the median sample-to-sample
// step of the first rows, so that rounding adds about 1e-16 of the noise variance at any
// scale (a series at 1e-8 +- 1e-11 and one at 1e6 + noise alike): for decimal text a power of
// ten 10^-8 to 10^-9 of that step, the digits taken as they are written (the same series at
// another power of ten gives the same integers); otherwise a power of two 2^-26 of it.
constexpr std::size_t kQuantumRows = 2000;
constexpr int kQuantumBitsBelowStep = 26;
constexpr int kQuantumDecadesBelowStep = 8;

// Chooses each text channel's quantum from its first rows (held back until then), then turns
// every row into integers relative to the channel's first value. Refuses a channel that does
// not move, or whose values repeat more often than not (its written resolution is coarser
// than its noise: the Allan variance would describe the rounding), or that would overflow.
class TextQuantizer {
 public:
  using Emit = std::function<void(std::uint64_t line, std::int64_t time_ns, const std::vector<std::int64_t>& values)>;
  TextQuantizer(const std::string& path, std::vector<Channel>& channels, Emit emit, double unit_factor = 1.0)
      : path_(path), channels_(channels), emit_(std::move(emit)), values_(channels.size()) {
    unit_factor_ = unit_factor;
  }

  // `values` in SI (the text times unit_factor), `texts` the same fields as written.
  void add(std::uint64_t line, std::int64_t time_ns, const std::vector<double>& values, const std::vector<host::text::DecimalText>& texts) {
    if (quanta_.empty()) {
      held_.push_back({line, time_ns, values, texts});
      if (held_.size() >= kQuantumRows) settle();
      return;
    }
    convert(line, time_ns, values, texts);
  }
  void finish() {
    if (quanta_.empty() && !held_.empty()) settle();
  }
  // False once every channel is quantized from its decimal digits: then `values` of exact
  // decimal text are not read (the reader need not make them).
  bool needs_values() const {
    return quanta_.empty() || std::any_of(decade_.begin(), decade_.end(), [](int d) { return d == kBinary; });
  }

 private:
  struct Row {
    std::uint64_t line;
    std::int64_t time_ns;
    std::vector<double> values;
    std::vector<host::text::DecimalText> texts;
  };
  void settle() {
    for (std::size_t c = 0; c < channels_.size(); ++c) {
      std::vector<double> steps;
      for (std::size_t i = 1; i < held_.size(); ++i) steps.push_back(std::fabs(held_[i].values[c] - held_[i - 1].values[c]));
      if (steps.empty()) throw InputError(path_ + ": fewer than 2 samples: nothing to analyse");
      const double smallest = grid_step(steps);
      const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
      std::nth_element(steps.begin(), middle, steps.end());
      double typical = *middle;
      if (typical == 0) {  // a quiet record on a coarse grid: its resolution is the smallest step
        for (double step : steps) {
          if (step > 0 && (typical == 0 || step < typical)) typical = step;
        }
      }
      if (typical == 0) {
        // It does not change at the resolution it is written with: nothing to analyse, said so
        // (an Allan deviation of 0 would claim a perfect sensor).
        channels_[c].not_analysed =
            "its values do not change over the first " + std::to_string(held_.size()) + " samples at the resolution they are written with";
        typical = 1;
      }
      choose_quantum(c, typical);
      channels_[c].scale = quanta_.back();
      channels_[c].offset = first_.back();
      channels_[c].lsb = smallest;
    }
    for (const Row& row : held_) convert(row.line, row.time_ns, row.values, row.texts);
    held_.clear();
  }
  // Decimal when every held value of the channel is plain decimal text, binary otherwise.
  void choose_quantum(std::size_t c, double typical) {
    bool decimal = true;
    for (const Row& row : held_) decimal = decimal && row.texts[c].exact;
    const int decade = static_cast<int>(std::floor(std::log10(typical / unit_factor_))) - kQuantumDecadesBelowStep;
    const std::optional<std::int64_t> first = decimal ? host::text::decimal_in_units(held_.front().texts[c], decade) : std::nullopt;
    decade_.push_back(first ? decade : kBinary);
    first_units_.push_back(first.value_or(0));
    quanta_.push_back(first ? std::pow(10.0, decade) * unit_factor_
                            : std::ldexp(1.0, static_cast<int>(std::floor(std::log2(typical))) - kQuantumBitsBelowStep));
    first_.push_back(held_.front().values[c]);
  }
  // The record's resolution: the smallest non-zero step, when every step is a whole multiple
  // of it (a sensor's LSB, e.g. 0.05 deg/s); 0 when the values are not on a grid.
  static double grid_step(const std::vector<double>& steps) {
    double smallest = 0;
    for (double step : steps) {
      if (step > 0 && (smallest == 0 || step < smallest)) smallest = step;
    }
    if (smallest == 0) return 0;
    for (double step : steps) {
      const double multiple = step / smallest;
      if (std::fabs(multiple - std::round(multiple)) > 1e-6 * std::max(1.0, multiple)) return 0;
    }
    return smallest;
  }
  void convert(std::uint64_t line, std::int64_t time_ns, const std::vector<double>& values,
               const std::vector<host::text::DecimalText>& texts) {
    for (std::size_t c = 0; c < channels_.size(); ++c) {
      std::optional<std::int64_t> units;
      if (decade_[c] != kBinary && texts[c].exact) units = host::text::decimal_in_units(texts[c], decade_[c]);
      if (decade_[c] != kBinary && !units) {
        const std::string value =
            texts[c].exact ? fmt::format("{}e{}", texts[c].digits, texts[c].exponent) : fmt::format("{:.17g}", values[c]);
        throw InputError(where(path_, line) + channels_[c].name + ": '" + value +
                         "' is not plain decimal text or too far from the channel's first value for its resolution");
      }
      const double steps =
          units ? static_cast<double>(static_cast<Int128>(*units) - first_units_[c]) : (values[c] - first_[c]) / quanta_[c];
      if (!(std::fabs(steps) < 4.6e18)) {
        throw InputError(where(path_, line) + channels_[c].name +
                         " moved more than 10^9 typical steps from its first "
                         "value: too large a range for one series");
      }
      values_[c] = units ? *units - first_units_[c] : std::llround(steps);
      // The estimator's cumulative sums are int64: refuse, never wrap.
      running_sum_[c] += steps;
      if (!(std::fabs(running_sum_[c]) < 4.6e18)) {
        throw InputError(where(path_, line) + channels_[c].name +
                         ": the running sum of its values left the estimator's "
                         "64-bit range (a record this long, this far from its first value); analyse it in parts");
      }
    }
    emit_(line, time_ns, values_);
  }

  std::string path_;
  std::vector<Channel>& channels_;
  Emit emit_;
  std::vector<Row> held_;
  static constexpr int kBinary = INT32_MIN;  // decade_ of a channel quantized in binary
  double unit_factor_ = 1.0;
  std::vector<double> quanta_, first_, running_sum_ = std::vector<double>(channels_.size(), 0.0);
  std::vector<int> decade_;
  std::vector<std::int64_t> first_units_;
  std::vector<std::int64_t> values_;
};

}  // namespace vimu::host::io
