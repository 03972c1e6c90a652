#include "vimu/host/motion/outlier_screen.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace vimu::host::motion {
namespace {

// Fewer first differences than this give no scale of their own: the piece's last one serves.
constexpr std::size_t kMinimumDifferences = 64;
constexpr double kMadToSigma = 1.0 / (0.6744897501960817 * 1.4142135623730951);

}  // namespace

OutlierScreen::OutlierScreen(std::size_t channels, const std::vector<double>& floor, OutlierOptions options, Pass pass,
                             Found found)
    : channels_(channels),
      floor_(floor),
      options_(options),
      pass_(std::move(pass)),
      found_(std::move(found)),
      repaired_(channels, 0),
      sigma_(channels, 0.0) {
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
  double least_step = 0;  // the least non-zero |difference|: the grid of a coarse record
  for (std::size_t i = std::max<std::size_t>(first, 1); i < end; ++i) {
    const double d = std::fabs(static_cast<double>(row(i)[channel] - row(i - 1)[channel]));
    scratch_.push_back(d);
    if (d > 0 && (least_step == 0 || d < least_step)) least_step = d;
  }
  if (scratch_.size() < kMinimumDifferences) return sigma_[channel];
  const auto middle = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 2);
  std::nth_element(scratch_.begin(), middle, scratch_.end());
  // Noise under the grid leaves most differences 0: the grid step is its scale then.
  const double robust = *middle > 0 ? *middle * kMadToSigma : least_step;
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

void OutlierScreen::judge(std::size_t end) {
  const std::size_t count = rows_.size() / channels_;
  for (std::size_t c = 0; c < channels_; ++c) sigma_[c] = block_sigma(c, judged_, std::min(count, end + kHalfWindow));
  const bool judgeable = count >= 2 * kHalfWindow + 1;
  for (std::size_t i = judged_; i < end; ++i) {
    Outlier worst{first_index_ + i, 0, 0.0, 0};
    std::copy(row(i), row(i) + channels_, repaired_.begin());
    for (std::size_t c = 0; judgeable && c < channels_; ++c) {
      if (!(sigma_[c] > 0)) continue;
      const std::int64_t median = window_median(c, i);
      const double sigmas = std::fabs(static_cast<double>(row(i)[c] - median)) / sigma_[c];
      if (sigmas <= options_.threshold_sigmas) continue;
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
    pass_(repaired_.data(), first_index_ + i);
  }
  judged_ = end;
}

}  // namespace vimu::host::motion
