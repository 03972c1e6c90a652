#pragma once
// The streaming Allan estimator as it was before the vectorized one (commit 6ce391c), kept
// verbatim (minus the block means) as the reference the new one must equal bit for bit.
//
// A streaming Allan-variance estimator for one integer series (raw LSB; any series with
// its tau0 works the same way, e.g. a clock's fractional frequency).
//
// theta_k = sum_{i<k} y_i is kept in int64, so every second difference
// d = theta[k+2m] - 2 theta[k+m] + theta[k] is exact, and d^2 accumulates exactly in 128 bits.
// Overlapping AVAR(m) = sum d^2 / (2 m^2 terms), non-overlapping uses k = 0, m, 2m, ...
//
// Bounded memory: cluster size m is evaluated every stride = max(1, 2^floor(log2(m / R)))
// samples (so at least every m / R), and all cluster sizes with one stride share one ring of
// 4R + 1 cumulative sums. Levels are log-spaced (levels_per_octave, m rounded to a multiple
// of its stride) and appear as soon as the data supports one term. R = kFullyOverlapping
// keeps every sum (memory grows with the data) and evaluates every k.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vimu/host/allan/streaming_allan.hpp"

namespace vimu::tests::previous {

using host::allan::EstimatorOptions;
using host::allan::LevelEstimate;

class PreviousStreamingAllan {
 public:
  explicit PreviousStreamingAllan(EstimatorOptions options = {});

  void push(std::int64_t value) { push(&value, 1); }
  void push(const std::int64_t* values, std::size_t count);

  std::uint64_t samples() const { return samples_; }
  // Levels with at least one overlapping term, ascending cluster size.
  std::vector<LevelEstimate> estimates() const;
  // Bytes of state held (grows with the data only for kFullyOverlapping).
  std::size_t state_bytes() const;
  const EstimatorOptions& options() const { return options_; }

 private:
  __extension__ typedef unsigned __int128 Sum;
  struct Level {
    std::uint64_t cluster_size;
    unsigned stride_log2;
    Sum sum_overlapping = 0;
    Sum sum_nonoverlapping = 0;
    std::uint64_t terms_overlapping = 0;
    std::uint64_t terms_nonoverlapping = 0;
    std::uint64_t next_nonoverlapping = 0;  // next t = k + 2m with k a multiple of m
  };
  // Cumulative sums at indices that are multiples of 2^stride_log2, newest last.
  struct Ring {
    unsigned stride_log2;
    std::vector<std::int64_t> values;            // circular, capacity 4R + 1
    std::size_t newest = 0;                      // slot of the newest value
    std::uint64_t newest_index = 0;              // sample index of the newest value
    std::vector<std::size_t> levels;             // indices into levels_ with this stride
    std::int64_t at(std::uint64_t index) const;  // theta at a multiple of the stride within the ring
    void push(std::uint64_t index, std::int64_t theta);
  };

  void process_block(const std::int64_t* values, std::size_t count);
  void add_levels_up_to(std::uint64_t samples);
  void evaluate_ring_level(Ring& ring, Level& level);
  unsigned stride_log2_for(std::uint64_t cluster_size) const;

  EstimatorOptions options_;
  std::uint64_t samples_ = 0;
  std::int64_t theta_ = 0;
  // Stride-1 levels read a contiguous window of cumulative sums (fast inner loops):
  // window_[i] = theta at index window_start_ + i.
  std::vector<std::int64_t> window_;
  std::uint64_t window_start_ = 0;
  std::vector<std::size_t> unit_stride_levels_;
  std::vector<Ring> rings_;  // rings_[j - 1] has stride 2^j
  std::vector<Level> levels_;
  unsigned next_level_index_ = 0;  // position in the log-spaced sequence of cluster sizes
  std::uint64_t next_cluster_size_ = 1;
};

}  // namespace vimu::tests::previous
