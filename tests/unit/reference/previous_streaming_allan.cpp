#include "previous_streaming_allan.hpp"

#include <cmath>
#include <stdexcept>

namespace vimu::tests::previous {

using host::allan::kFullyOverlapping;
namespace {

constexpr std::size_t kBlock = 1024;
__extension__ typedef __int128 Signed128;

}  // namespace

std::int64_t PreviousStreamingAllan::Ring::at(std::uint64_t index) const {
  const auto back = static_cast<std::size_t>((newest_index - index) >> stride_log2);  // < capacity
  return values[newest >= back ? newest - back : newest + values.size() - back];
}

void PreviousStreamingAllan::Ring::push(std::uint64_t index, std::int64_t theta) {
  newest = newest + 1 == values.size() ? 0 : newest + 1;
  values[newest] = theta;
  newest_index = index;
}

PreviousStreamingAllan::PreviousStreamingAllan(EstimatorOptions options) : options_(options) {
  if (options_.levels_per_octave == 0) throw std::invalid_argument("levels per octave must be at least 1");
  window_.reserve(options_.overlap == kFullyOverlapping ? kBlock : 4 * options_.overlap + 1 + 2 * kBlock);
  window_.push_back(0);  // theta_0
}

unsigned PreviousStreamingAllan::stride_log2_for(std::uint64_t cluster_size) const {
  if (options_.overlap == kFullyOverlapping || cluster_size < 2 * options_.overlap) return 0;
  unsigned log2 = 0;
  while ((options_.overlap << (log2 + 1)) <= cluster_size) ++log2;
  return log2;
}

void PreviousStreamingAllan::add_levels_up_to(std::uint64_t samples) {
  while (2 * next_cluster_size_ <= samples) {
    const std::uint64_t m = next_cluster_size_;
    const unsigned stride_log2 = stride_log2_for(m);
    levels_.push_back(Level{m, stride_log2, 0, 0, 0, 0, 2 * m});
    const std::size_t index = levels_.size() - 1;
    if (stride_log2 == 0) {
      unit_stride_levels_.push_back(index);
    } else if (stride_log2 <= rings_.size()) {
      rings_[stride_log2 - 1].levels.push_back(index);
    }  // else: registered when its ring is created
    // The next cluster size: the next log-spaced value, rounded to a multiple of its stride.
    for (;;) {
      ++next_level_index_;
      const double ideal = std::pow(2.0, static_cast<double>(next_level_index_) / options_.levels_per_octave);
      auto candidate = static_cast<std::uint64_t>(std::llround(ideal));
      const std::uint64_t stride = std::uint64_t{1} << stride_log2_for(candidate);
      candidate = std::max(stride, (candidate + stride / 2) / stride * stride);
      if (candidate > m) {
        next_cluster_size_ = candidate;
        break;
      }
    }
  }
}

void PreviousStreamingAllan::evaluate_ring_level(Ring& ring, Level& level) {
  const std::uint64_t t = ring.newest_index;
  const std::uint64_t m = level.cluster_size;
  if (t < 2 * m) return;
  // theta at t, t - m and t - 2m: m / stride slots apart in the circular buffer.
  const std::size_t capacity = ring.values.size();
  const std::int64_t* values = ring.values.data();
  const auto step = static_cast<std::size_t>(m >> ring.stride_log2);
  const std::size_t now = ring.newest;
  const std::size_t middle = now >= step ? now - step : now + capacity - step;
  const std::size_t oldest = middle >= step ? middle - step : middle + capacity - step;
  const std::int64_t d = values[now] - 2 * values[middle] + values[oldest];
  const Sum square = static_cast<Sum>(static_cast<Signed128>(d) * d);
  level.sum_overlapping += square;
  ++level.terms_overlapping;
  if (t == level.next_nonoverlapping) {  // k = t - 2m is a multiple of m
    level.sum_nonoverlapping += square;
    ++level.terms_nonoverlapping;
    level.next_nonoverlapping += m;
  }
}

void PreviousStreamingAllan::process_block(const std::int64_t* values, std::size_t count) {
  const std::uint64_t first_new = samples_ + 1;
  for (std::size_t i = 0; i < count; ++i) {
    theta_ += values[i];
    window_.push_back(theta_);
  }
  samples_ += count;
  const std::uint64_t last = samples_;
  add_levels_up_to(last);

  // Stride-1 levels: branch-free loops over the contiguous window.
  const std::int64_t* w = window_.data();
  const std::uint64_t start = window_start_;
  for (std::size_t level_index : unit_stride_levels_) {
    Level& level = levels_[level_index];
    const std::uint64_t m = level.cluster_size;
    const std::uint64_t from = std::max(first_new, 2 * m);
    if (from > last) continue;
    Sum sum = 0;
    for (std::uint64_t t = from; t <= last; ++t) {
      const std::int64_t d = w[t - start] - 2 * w[t - m - start] + w[t - 2 * m - start];
      sum += static_cast<Sum>(static_cast<Signed128>(d) * d);
    }
    level.sum_overlapping += sum;
    level.terms_overlapping += last - from + 1;
    for (std::uint64_t t = (from + m - 1) / m * m; t <= last; t += m) {
      const std::int64_t d = w[t - start] - 2 * w[t - m - start] + w[t - 2 * m - start];
      level.sum_nonoverlapping += static_cast<Sum>(static_cast<Signed128>(d) * d);
      ++level.terms_nonoverlapping;
    }
  }

  // Longer strides: rings fed at multiples of their stride, in index order.
  if (options_.overlap != kFullyOverlapping) {
    const std::uint64_t ring_span = 2 * options_.overlap;  // ring j starts at t = 2R 2^j
    for (std::uint64_t t = first_new + (first_new & 1U); t <= last; t += 2) {
      const std::int64_t theta = w[t - start];
      const auto max_log2 = static_cast<unsigned>(__builtin_ctzll(t));
      for (unsigned j = 1; j <= max_log2; ++j) {
        if (j > rings_.size()) {
          if (t != (ring_span << j)) break;
          // Create ring j, seeded from ring j - 1 (or the window) which covers [0, t].
          Ring ring{j, std::vector<std::int64_t>(4 * options_.overlap + 1, 0), 0, 0, {}};
          ring.newest = ring.values.size() - 1;
          for (std::uint64_t index = 0; index < t; index += std::uint64_t{1} << j) {
            const std::int64_t seed = j == 1 ? w[index - start] : rings_[j - 2].at(index);
            ring.push(index, seed);
          }
          for (std::size_t level_index = 0; level_index < levels_.size(); ++level_index) {
            if (levels_[level_index].stride_log2 == j) ring.levels.push_back(level_index);
          }
          rings_.push_back(std::move(ring));
        }
        Ring& ring = rings_[j - 1];
        ring.push(t, theta);
        for (std::size_t level_index : ring.levels) evaluate_ring_level(ring, levels_[level_index]);
      }
    }
    // Keep only what the stride-1 levels and ring seeding can still need.
    const std::uint64_t keep = 4 * options_.overlap + 1;
    if (last + 1 - window_start_ > keep + kBlock) {
      const std::uint64_t drop = last + 1 - keep - window_start_;
      window_.erase(window_.begin(), window_.begin() + static_cast<std::ptrdiff_t>(drop));
      window_start_ += drop;
    }
  }
}

void PreviousStreamingAllan::push(const std::int64_t* values, std::size_t count) {
  while (count > 0) {
    const std::size_t chunk = std::min(count, kBlock);
    process_block(values, chunk);
    values += chunk;
    count -= chunk;
  }
}

std::vector<LevelEstimate> PreviousStreamingAllan::estimates() const {
  std::vector<LevelEstimate> out;
  for (const Level& level : levels_) {
    if (level.terms_overlapping == 0) continue;
    LevelEstimate e;
    e.cluster_size = level.cluster_size;
    e.stride = std::uint64_t{1} << level.stride_log2;
    e.terms_overlapping = level.terms_overlapping;
    e.terms_nonoverlapping = level.terms_nonoverlapping;
    const long double m = static_cast<long double>(level.cluster_size);
    e.avar_overlapping = static_cast<double>(static_cast<long double>(level.sum_overlapping) /
                                             (2.0L * m * m * static_cast<long double>(level.terms_overlapping)));
    if (level.terms_nonoverlapping > 0) {
      e.avar_nonoverlapping = static_cast<double>(static_cast<long double>(level.sum_nonoverlapping) /
                                                  (2.0L * m * m * static_cast<long double>(level.terms_nonoverlapping)));
    }
    out.push_back(e);
  }
  return out;
}

std::size_t PreviousStreamingAllan::state_bytes() const {
  std::size_t bytes = sizeof(*this) + window_.capacity() * sizeof(std::int64_t) + levels_.capacity() * sizeof(Level) +
                      unit_stride_levels_.capacity() * sizeof(std::size_t) + rings_.capacity() * sizeof(Ring);
  for (const Ring& ring : rings_) {
    bytes += ring.values.capacity() * sizeof(std::int64_t) + ring.levels.capacity() * sizeof(std::size_t);
  }
  return bytes;
}

}  // namespace vimu::tests::previous
