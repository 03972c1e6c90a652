#include "vimu/host/motion/outlier_screen.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cmath>
#include <utility>

namespace vimu::host::motion {
namespace {

// Fewer first differences than this give no scale of their own: the piece's last one serves.
constexpr std::size_t kMinimumDifferences = 64;
constexpr double kMadToSigma = 1.0 / (0.6744897501960817 * 1.4142135623730951);

// The k-th smallest of non-negative values no larger than `largest` (the value nth_element
// finds), in two passes: a histogram of the values' top bits, then a selection within the one
// bucket that holds it. Reorders `values`. About 5 x faster than nth_element on a block.
std::int64_t kth_smallest(std::vector<std::int64_t>& values, std::size_t k, std::int64_t largest) {
  constexpr std::size_t kBuckets = 2048;
  unsigned shift = 0;
  while ((largest >> shift) >= static_cast<std::int64_t>(kBuckets)) ++shift;
  std::array<std::uint32_t, kBuckets> counts{};
  for (const std::int64_t v : values) ++counts[static_cast<std::size_t>(v >> shift)];
  std::size_t bucket = 0, before = 0;
  while (before + counts[bucket] <= k) before += counts[bucket++];
  std::size_t kept = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (static_cast<std::size_t>(values[i] >> shift) == bucket) values[kept++] = values[i];
  }
  const auto nth = values.begin() + static_cast<std::ptrdiff_t>(k - before);
  std::nth_element(values.begin(), nth, values.begin() + static_cast<std::ptrdiff_t>(kept));
  return *nth;
}

}  // namespace

OutlierScreen::OutlierScreen(std::size_t channels, const std::vector<double>& floor, OutlierOptions options, Pass pass, Found found)
    : channels_(channels),
      floor_(floor),
      options_(options),
      pass_(std::move(pass)),
      found_(std::move(found)),
      repaired_(channels, 0),
      sigma_(channels, 0.0),
      calm_(channels, false) {
  floor_.resize(channels_, 1.0);
  rows_.reserve((options_.block_samples + 3 * kHalfWindow) * channels_);
}

void OutlierScreen::push(const std::int64_t* values) {
  rows_.insert(rows_.end(), values, values + channels_);
  ++pushed_;
  const std::size_t count = rows_.size() / channels_;
  if (count - judged_ < options_.block_samples + kHalfWindow) return;
  judge(count - kHalfWindow);
  const std::size_t drop = judged_ - kHalfWindow;  // keep kHalfWindow judged rows as context
  rows_.erase(rows_.begin(), rows_.begin() + static_cast<std::ptrdiff_t>(drop * channels_));
  judged_ -= drop;
  first_index_ += drop;
}

void OutlierScreen::gap() {
  judge(rows_.size() / channels_);
  rows_.clear();
  judged_ = 0;
  first_index_ = pushed_;
  std::fill(sigma_.begin(), sigma_.end(), 0.0);
}

void OutlierScreen::finish() { judge(rows_.size() / channels_); }

double OutlierScreen::block_sigma(std::size_t channel, std::size_t first, std::size_t end) const {
  scratch_.clear();
  std::int64_t least_step = 0;  // the least non-zero |difference|: the grid of a coarse record
  std::int64_t largest = 0;
  for (std::size_t i = std::max<std::size_t>(first, 1); i < end; ++i) {
    const std::int64_t d = std::abs(row(i)[channel] - row(i - 1)[channel]);
    scratch_.push_back(d);
    largest = std::max(largest, d);
    if (d > 0 && (least_step == 0 || d < least_step)) least_step = d;
  }
  if (scratch_.size() < kMinimumDifferences) return sigma_[channel];
  const std::int64_t median = kth_smallest(scratch_, scratch_.size() / 2, largest);
  // Noise under the grid leaves most differences 0: the grid step is its scale then.
  const double robust = median > 0 ? static_cast<double>(median) * kMadToSigma : static_cast<double>(least_step);
  return std::max(robust, floor_[channel]);
}

// The median of the (up to) 7 samples around row i on one channel.
std::int64_t OutlierScreen::window_median(std::size_t channel, std::size_t i) const {
  const std::size_t count = rows_.size() / channels_;
  const std::size_t first = i >= kHalfWindow ? i - kHalfWindow : 0;
  const std::size_t end = std::min(count, i + kHalfWindow + 1);
  std::int64_t window[2 * kHalfWindow + 1];
  std::size_t n = 0;
  for (std::size_t j = first; j < end; ++j) window[n++] = row(j)[channel];
  std::nth_element(window, window + n / 2, window + n);
  return window[n / 2];
}

// Whether row i can lie beyond the threshold from its window's median: if it is above the
// median by more, the 4 values at or below the median are others lying that far below it (so
// with fewer than 4 such on each side it cannot be). A shortcut past the median for almost
// every row; kept a little inside the threshold so that it never skips one the median test
// would flag.
bool OutlierScreen::may_be_outlier(std::size_t channel, std::size_t i) const {
  const std::size_t count = rows_.size() / channels_;
  if (i < kHalfWindow || i + kHalfWindow >= count) return true;  // a short window: the median decides
  const double limit = 0.999 * options_.threshold_sigmas * sigma_[channel];
  const std::int64_t x = row(i)[channel];
  const std::int64_t* values = row(0) + channel;
  auto far = [&](std::size_t j) { return std::fabs(static_cast<double>(x - values[j * channels_])) > limit; };
  // Four of the six others far: one of the two neighbours, or else all four beyond them.
  if (!far(i - 1) && !far(i + 1) && !far(i - 2)) return false;
  std::size_t below = 0, above = 0;
  for (std::size_t j = i - kHalfWindow; j <= i + kHalfWindow; ++j) {
    const double d = static_cast<double>(x - row(j)[channel]);
    below += d > limit ? 1U : 0U;
    above += -d > limit ? 1U : 0U;
  }
  return below >= kHalfWindow + 1 || above >= kHalfWindow + 1;
}

// Whether no full-window row of [judged_, end) can be flagged on this channel: every row's
// distance to its neighbours and to the one before those, the three that may_be_outlier
// tests, is bounded by |d_j| + |d_j-1| (d: first differences), and the largest such sum is
// inside the threshold. One pass over the block instead of three tests a row.
bool OutlierScreen::calm(std::size_t channel, std::size_t end) const {
  const std::size_t count = rows_.size() / channels_;
  const std::size_t first = std::max(judged_, kHalfWindow), last = std::min(end, count - kHalfWindow);
  const double limit = 0.999 * options_.threshold_sigmas * sigma_[channel];
  const std::int64_t* values = row(0) + channel;
  std::int64_t largest = 0;
  for (std::size_t j = first; j <= last && first < last; ++j) {
    const std::int64_t now = values[j * channels_], before = values[(j - 1) * channels_], earlier = values[(j - 2) * channels_];
    largest = std::max(largest, std::abs(now - before) + std::abs(before - earlier));
  }
  return !(static_cast<double>(largest) > limit);
}

void OutlierScreen::judge(std::size_t end) {
  const std::size_t count = rows_.size() / channels_;
  for (std::size_t c = 0; c < channels_; ++c) sigma_[c] = block_sigma(c, judged_, std::min(count, end + kHalfWindow));
  const bool judgeable = count >= 2 * kHalfWindow + 1;
  for (std::size_t c = 0; c < channels_; ++c) calm_[c] = judgeable && sigma_[c] > 0 && calm(c, end);
  for (std::size_t i = judged_; i < end; ++i) {
    Outlier worst{first_index_ + i, 0, 0.0, 0};
    const bool full_window = i >= kHalfWindow && i + kHalfWindow < count;
    for (std::size_t c = 0; judgeable && c < channels_; ++c) {
      if (!(sigma_[c] > 0) || (full_window && calm_[c]) || !may_be_outlier(c, i)) continue;
      const std::int64_t median = window_median(c, i);
      const double sigmas = std::fabs(static_cast<double>(row(i)[c] - median)) / sigma_[c];
      if (sigmas <= options_.threshold_sigmas) continue;
      if (worst.channels == 0) std::copy(row(i), row(i) + channels_, repaired_.begin());
      repaired_[c] = median;
      ++worst.channels;
      if (sigmas > worst.sigmas) {
        worst.channel = c;
        worst.sigmas = sigmas;
      }
    }
    if (worst.channels > 0) {
      ++outliers_;
      found_(worst);
    }
    pass_(worst.channels > 0 ? repaired_.data() : row(i), first_index_ + i);
  }
  judged_ = end;
}

}  // namespace vimu::host::motion
