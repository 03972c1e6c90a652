#pragma once
// A streaming Allan-variance estimator for one integer series (raw LSB; any series with
// its tau0 works the same way, e.g. a clock's fractional frequency).
//
// theta_k = sum_{i<k} y_i is kept in int64, so every second difference
// d = theta[k+2m] - 2 theta[k+m] + theta[k] is exact, and d^2 accumulates exactly in 128 bits.
// Overlapping AVAR(m) = sum d^2 / (2 m^2 terms), non-overlapping uses k = 0, m, 2m, ...
//
// Bounded memory: cluster size m is evaluated every stride = max(1, 2^floor(log2(m / R)))
// samples (so at least every m / R), and all cluster sizes with one stride share one grid of
// the 4R + 1 newest cumulative sums at multiples of the stride. Levels are log-spaced (levels_per_octave, m rounded to a multiple
// of its stride) and appear as soon as the data supports one term. R = kFullyOverlapping
// keeps every sum (memory grows with the data) and evaluates every k.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vimu/host/allan/block_means.hpp"

namespace vimu::host::allan {

inline constexpr std::uint64_t kFullyOverlapping = 0;

struct EstimatorOptions {
  unsigned levels_per_octave = 8;
  std::uint64_t overlap = 64;  // R; kFullyOverlapping for the fully overlapping estimator
};

struct LevelEstimate {
  std::uint64_t cluster_size = 0;  // m (tau = m tau0)
  std::uint64_t stride = 1;        // overlapping terms every `stride` samples
  std::uint64_t terms_overlapping = 0;
  std::uint64_t terms_nonoverlapping = 0;
  double avar_overlapping = 0;     // raw units squared
  double avar_nonoverlapping = 0;  // 0 without terms
};

class StreamingAllan {
 public:
  explicit StreamingAllan(EstimatorOptions options = {});

  void push(std::int64_t value) { push(&value, 1); }
  void push(const std::int64_t* values, std::size_t count);

  std::uint64_t samples() const { return samples_; }
  // Levels with at least one overlapping term, ascending cluster size.
  std::vector<LevelEstimate> estimates() const;
  // Bytes of state held (grows with the data only for kFullyOverlapping).
  std::size_t state_bytes() const;
  const EstimatorOptions& options() const { return options_; }
  // The bounded block-sum history of the same series (for the likelihood of K).
  const BlockMeans& block_means() const { return blocks_; }

 private:
  __extension__ typedef unsigned __int128 Sum;
  struct Level {
    std::uint64_t cluster_size;
    unsigned stride_log2;
    Sum sum_overlapping = 0;
    Sum sum_nonoverlapping = 0;
    std::uint64_t terms_overlapping = 0;
    std::uint64_t terms_nonoverlapping = 0;
    unsigned char path = 0;   // the exact sum that sufficed last (narrow, split, wide)
    unsigned char calls = 0;  // wraps; the narrow sum is tried again every 64 calls
  };
  // Cumulative sums at the multiples of 2^stride_log2, contiguous and oldest first, so that
  // every cluster size with this stride sums its new terms in one branch-free loop. Grid 0
  // holds every sample; with R > 0 each grid keeps the 4R + 1 newest values a level can read.
  struct Grid {
    unsigned stride_log2;
    std::vector<std::int64_t> theta;  // theta[i] = theta at sample index (first_index + i) << stride_log2
    std::uint64_t first_index = 0;    // in units of the stride
    std::vector<std::size_t> levels;  // indices into levels_ with this stride
    std::uint64_t end_index() const { return first_index + theta.size(); }  // one past the newest
  };

  void process_block(const std::int64_t* values, std::size_t count);
  void add_levels_up_to(std::uint64_t samples);
  void extend_grids(std::uint64_t last);
  void evaluate_level(const Grid& grid, Level& level, std::uint64_t first_new);
  void trim(Grid& grid) const;
  unsigned stride_log2_for(std::uint64_t cluster_size) const;

  EstimatorOptions options_;
  std::uint64_t samples_ = 0;
  std::int64_t theta_ = 0;
  std::vector<Grid> grids_;  // grids_[j] has stride 2^j
  std::vector<Level> levels_;
  unsigned next_level_index_ = 0;  // position in the log-spaced sequence of cluster sizes
  std::uint64_t next_cluster_size_ = 1;
  BlockMeans blocks_;
};

}  // namespace vimu::host::allan
