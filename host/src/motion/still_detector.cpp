#include "vimu/host/motion/still_detector.hpp"

#include <algorithm>
#include <cmath>

#include "vimu/host/allan/chi_squared.hpp"

namespace vimu::host::motion {
namespace {
constexpr std::uint64_t kMinDifferenceTerms = 8;
constexpr double kRatioMemory = 1024;  // the learned ratio averages about this many pairs
constexpr double kRatioInertia = 16;   // ... and starts as if from this many at 1
// Only pairs inside confirmed still runs teach the ratio (a pair under the detection threshold
// may still be a slow motion, which would teach a larger ratio, hide more motion, and so on),
// and of those the ones under T's 0.999 quantile, each channel's share clipped.
constexpr double kLearnQuantile = 0.999;
}  // namespace

StillDetector::StillDetector(std::size_t channels, double rate_hz, const std::vector<double>& rounding_variance, StillOptions options,
                             StillSample on_still, StillRunEnd on_run_end)
    : channels_(channels), options_(options), on_still_(std::move(on_still)), on_run_end_(std::move(on_run_end)) {
  for (std::size_t c = 0; c < channels; ++c) noise_.emplace_back(c < rounding_variance.size() ? rounding_variance[c] : 0.0);
  if (!options_.detect) return;
  options_.scales = std::max(1u, options_.scales);
  block_ = static_cast<std::size_t>(std::max(4.0, std::round(options_.block_s * rate_hz)));
  std::uint64_t longest = 1;
  for (unsigned s = 0; s < options_.scales; ++s) {
    Scale scale;
    scale.blocks_per = longest;
    scale.sum.assign(channels, 0);
    scale.previous_mean.assign(channels, 0);
    scale.ratio.assign(channels, 1);
    scales_.push_back(std::move(scale));
    if (s + 1 < options_.scales) longest *= 10;
  }
  lag_blocks_ = 2 * longest;
  min_run_blocks_ =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(options_.min_still_s * rate_hz / static_cast<double>(block_))));
  capacity_ = lag_blocks_ + min_run_blocks_ + 4;
  ring_.assign(capacity_ * block_ * channels_, 0);
  moving_.assign(capacity_, 0);
  block_sum_.assign(channels, 0);
  thresholds_.assign(channels + 1, 0);
  learn_below_.assign(channels + 1, 0);
  for (std::size_t k = 1; k <= channels; ++k) {
    thresholds_[k] = allan::chi_squared_quantile(1 - options_.false_alarm, static_cast<double>(k));
    learn_below_[k] = allan::chi_squared_quantile(kLearnQuantile, static_cast<double>(k));
  }
}

std::size_t StillDetector::state_bytes() const {
  std::size_t bytes = sizeof(*this) + ring_.capacity() * sizeof(std::int64_t) + moving_.capacity() +
                      (thresholds_.capacity() + block_sum_.capacity()) * sizeof(double) + noise_.capacity() * sizeof(DifferenceNoise);
  bytes += scales_.size() *
           (sizeof(Scale) + 3 * channels_ * sizeof(double) + kMaxPendingPairs * (sizeof(PendingPair) + channels_ * sizeof(double)));
  return bytes;
}

void StillDetector::push(const std::int64_t* values) {
  ++samples_;
  for (std::size_t c = 0; c < channels_; ++c) noise_[c].push(values[c]);
  if (!options_.detect) {
    ++still_samples_;
    run_confirmed_ = true;
    on_still_(values, samples_ - 1);
    return;
  }
  std::copy(values, values + channels_, slot(completed_) + filled_ * channels_);
  if (++filled_ == block_) {
    filled_ = 0;
    complete_block();
  }
}

void StillDetector::complete_block() {
  const std::uint64_t j = completed_;
  moving_[j % capacity_] = flag_next_ ? 1 : 0;
  flag_next_ = false;
  const std::int64_t* samples = slot(j);
  std::fill(block_sum_.begin(), block_sum_.end(), 0.0);
  for (std::size_t i = 0; i < block_; ++i) {
    for (std::size_t c = 0; c < channels_; ++c) block_sum_[c] += static_cast<double>(samples[i * channels_ + c]);
  }
  ++completed_;
  for (Scale& scale : scales_) {
    for (std::size_t c = 0; c < channels_; ++c) scale.sum[c] += block_sum_[c];
    if (++scale.filled < scale.blocks_per) continue;
    test_scale(scale, j);
    std::fill(scale.sum.begin(), scale.sum.end(), 0.0);
    scale.filled = 0;
  }
  while (decided_ + lag_blocks_ < completed_) decide(decided_++, block_);
}

void StillDetector::test_scale(Scale& scale, std::uint64_t last_base_block) {
  const double length = static_cast<double>(scale.blocks_per * block_);
  const bool enough = std::all_of(noise_.begin(), noise_.end(), [](const auto& n) { return n.terms() >= kMinDifferenceTerms; });
  if (scale.has_previous && enough) {
    double statistic = 0;
    std::size_t active = 0;
    std::vector<double>& ratio = scale.ratio;
    for (std::size_t c = 0; c < channels_; ++c) {
      const double floor = noise_[c].raw_white_variance() / length;
      if (!(floor > 0)) continue;  // a channel that has not changed yet
      const double d = scale.sum[c] / length - scale.previous_mean[c];
      statistic += d * d / (2 * floor * ratio[c]);
      ++active;
    }
    if (active > 0 && statistic > thresholds_[active]) {
      // Both blocks of the pair and one base block either side.
      const std::uint64_t span = 2 * scale.blocks_per;
      const std::uint64_t first = last_base_block + 1 >= span + 1 ? last_base_block - span : 0;
      for (std::uint64_t b = std::max(first, decided_); b <= last_base_block; ++b) moving_[b % capacity_] = 1;
      flag_next_ = true;
    } else if (active > 0 && statistic <= learn_below_[active]) {
      // Kept until both blocks are decided: learnt from if they end up in a confirmed still run.
      PendingPair pair;
      pair.first_block = last_base_block + 1 >= 2 * scale.blocks_per ? last_base_block + 1 - 2 * scale.blocks_per : 0;
      pair.last_block = last_base_block;
      pair.shares.assign(channels_, -1.0);
      for (std::size_t c = 0; c < channels_; ++c) {
        const double floor = noise_[c].raw_white_variance() / length;
        if (!(floor > 0)) continue;
        const double d = scale.sum[c] / length - scale.previous_mean[c];
        pair.shares[c] = std::min(d * d / (2 * floor), ratio[c] * learn_below_[1]);
      }
      if (scale.pending.size() < kMaxPendingPairs) scale.pending.push_back(std::move(pair));
    }
  }
  for (std::size_t c = 0; c < channels_; ++c) scale.previous_mean[c] = scale.sum[c] / length;
  scale.has_previous = true;
}

void StillDetector::emit(std::uint64_t block, std::size_t samples) {
  const std::int64_t* values = slot(block);
  for (std::size_t i = 0; i < samples; ++i) on_still_(values + i * channels_, piece_start_ + block * block_ + i);
  still_samples_ += samples;
}

void StillDetector::drop_held() {
  moving_samples_ += run_samples_;
  run_blocks_ = run_samples_ = 0;
}

void StillDetector::learn_up_to(std::uint64_t block, bool still_run) {
  for (Scale& scale : scales_) {
    while (!scale.pending.empty() && scale.pending.front().first_block <= block) {
      const PendingPair& pair = scale.pending.front();
      if (pair.last_block > block) {
        if (still_run) break;  // not decided yet
        scale.pending.pop_front();
        continue;
      }
      if (still_run && pair.first_block >= confirmed_start_) {
        ++scale.learned;
        const double weight = 1.0 / std::min(static_cast<double>(scale.learned) + kRatioInertia, kRatioMemory);
        for (std::size_t c = 0; c < channels_; ++c) {
          if (pair.shares[c] < 0) continue;
          scale.ratio[c] = std::clamp(scale.ratio[c] + weight * (pair.shares[c] - scale.ratio[c]), 1.0, options_.max_noise_ratio);
        }
      }
      scale.pending.pop_front();
    }
  }
}

void StillDetector::decide(std::uint64_t block, std::size_t samples) {
  const bool moving = moving_[block % capacity_] != 0;
  last_moving_ = moving;
  if (moving) {
    learn_up_to(block, false);
    piece_moved_ = true;
    moving_samples_ += samples;
    if (run_confirmed_) {
      on_run_end_();
      run_confirmed_ = false;
    } else {
      drop_held();
    }
    run_blocks_ = run_samples_ = 0;
    return;
  }
  if (run_confirmed_) {
    emit(block, samples);
    learn_up_to(block, true);
    return;
  }
  if (run_blocks_ == 0) run_start_ = block;
  ++run_blocks_;
  run_samples_ += samples;
  if (run_blocks_ < min_run_blocks_) return;
  for (std::uint64_t b = run_start_; b <= block; ++b) emit(b, b == block ? samples : block_);
  run_confirmed_ = true;
  confirmed_start_ = run_start_;
  ++still_runs_;
  run_blocks_ = run_samples_ = 0;
  learn_up_to(block, true);
}

void StillDetector::end_piece() {
  while (decided_ < completed_) decide(decided_++, block_);
  if (filled_ > 0) {
    // The last, partial block: moving if its pair said so or the block before it moved.
    moving_[completed_ % capacity_] = (flag_next_ || (completed_ > 0 && last_moving_)) ? 1 : 0;
    decide(completed_, filled_);
  }
  if (!run_confirmed_ && run_blocks_ > 0) {
    if (piece_moved_) {
      drop_held();
    } else {  // the piece never moved: pass it on whole, however short
      for (std::uint64_t b = run_start_; b < run_start_ + run_blocks_; ++b) {
        emit(b, b + 1 == run_start_ + run_blocks_ && filled_ > 0 ? filled_ : block_);
      }
      run_confirmed_ = true;
      ++still_runs_;
    }
  }
  if (run_confirmed_) on_run_end_();
  run_confirmed_ = false;
  run_blocks_ = run_samples_ = 0;
  completed_ = decided_ = 0;
  filled_ = 0;
  piece_start_ = samples_;
  flag_next_ = false;
  piece_moved_ = false;
  for (Scale& scale : scales_) {
    std::fill(scale.sum.begin(), scale.sum.end(), 0.0);
    scale.filled = 0;
    scale.has_previous = false;
    scale.pending.clear();
  }
}

void StillDetector::gap() {
  for (DifferenceNoise& n : noise_) n.restart();
  if (!options_.detect) {
    if (run_confirmed_) on_run_end_();
    run_confirmed_ = false;
    return;
  }
  end_piece();
}

void StillDetector::finish() { gap(); }

}  // namespace vimu::host::motion
