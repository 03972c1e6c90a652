#include "vimu/host/allan/streaming_allan.hpp"

#include <cmath>
#include <stdexcept>

namespace vimu::host::allan {
namespace {

constexpr std::size_t kBlock = 1024;
__extension__ typedef __int128 Signed128;
__extension__ typedef unsigned __int128 Unsigned128;

// AVX-512, AVX2 and portable clones, chosen at load time (GCC on x86-64 with glibc).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define VIMU_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define VIMU_VECTOR_CLONES
#endif

// The sum of d^2 over `count` grid values for one cluster size (m grid values apart), in 64-bit lanes:
// exact when every d is in [-2^26, 2^26) (then d^2 <= 2^52 and kBlock terms sum below 2^64),
// else `wide` says so (d + 2^26, ORed over all terms, reaches 2^27). d is formed in unsigned
// arithmetic: the wrapped value is the true d whenever that fits int64, as in the 128-bit path.
struct NarrowSum {
  std::uint64_t sum;
  bool wide;
};
constexpr std::uint64_t kNarrowLimit = std::uint64_t{1} << 26;
static_assert(kBlock <= ~std::uint64_t{0} / (kNarrowLimit * kNarrowLimit), "a block of narrow squares fits 64 bits");

VIMU_VECTOR_CLONES
NarrowSum narrow_sum_of_squares(const std::int64_t* theta, std::uint64_t m, std::uint64_t count) {
  // theta[i] is theta at t = from + i; theta[i - m] and theta[i - 2m] precede it.
  std::uint64_t sum = 0, bits = 0;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t d =
        static_cast<std::uint64_t>(theta[i]) - 2 * static_cast<std::uint64_t>(theta[i - m]) + static_cast<std::uint64_t>(theta[i - 2 * m]);
    bits |= d + kNarrowLimit;
    const auto narrow = static_cast<std::int64_t>(static_cast<std::int32_t>(d));
    sum += static_cast<std::uint64_t>(narrow * narrow);
  }
  return {sum, bits >= 2 * kNarrowLimit};
}

// The same for every |d| < 2^48, exact in three 64-bit lanes: with |d| = h 2^24 + l,
// d^2 = h^2 2^48 + h l 2^25 + l^2, each part below 2^48 per term and below 2^58 per block.
struct SplitSum {
  Unsigned128 sum;
  bool wide;
};
constexpr unsigned kSplitBits = 24;

VIMU_VECTOR_CLONES
SplitSum split_sum_of_squares(const std::int64_t* theta, std::uint64_t m, std::uint64_t count) {
  std::uint64_t high = 0, cross = 0, low = 0, bits = 0;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t d =
        static_cast<std::uint64_t>(theta[i]) - 2 * static_cast<std::uint64_t>(theta[i - m]) + static_cast<std::uint64_t>(theta[i - 2 * m]);
    const auto sign = static_cast<std::uint64_t>(static_cast<std::int64_t>(d) >> 63);
    const std::uint64_t magnitude = (d ^ sign) - sign;
    bits |= magnitude;
    // 32-bit factors, so each product is one widening multiply.
    const auto h = static_cast<std::uint32_t>(magnitude >> kSplitBits);
    const auto l = static_cast<std::uint32_t>(magnitude & ((std::uint64_t{1} << kSplitBits) - 1));
    high += std::uint64_t{h} * h;
    cross += std::uint64_t{h} * l;
    low += std::uint64_t{l} * l;
  }
  const Unsigned128 sum = (Unsigned128{high} << (2 * kSplitBits)) + (Unsigned128{cross} << (kSplitBits + 1)) + low;
  return {sum, (bits >> (2 * kSplitBits)) != 0};
}
static_assert(kBlock <= (std::uint64_t{1} << (64 - 2 * kSplitBits)) / 4, "a block of split parts fits 64 bits");

Unsigned128 wide_sum_of_squares(const std::int64_t* theta, std::uint64_t m, std::uint64_t count) {
  Unsigned128 sum = 0;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::int64_t d = theta[i] - 2 * theta[i - m] + theta[i - 2 * m];
    sum += static_cast<Unsigned128>(static_cast<Signed128>(d) * d);
  }
  return sum;
}

// The sum by the cheapest exact path, starting from the one that last sufficed (`path`: 0
// narrow, 1 split, 2 wide) and trying the narrow one again every 64 calls.
Unsigned128 sum_of_squares(const std::int64_t* theta, std::uint64_t m, std::uint64_t count, unsigned char& path, unsigned char& calls) {
  if (++calls % 64 == 0) path = 0;
  if (path == 0) {
    const NarrowSum narrow = narrow_sum_of_squares(theta, m, count);
    if (!narrow.wide) return narrow.sum;
    path = 1;
  }
  if (path == 1) {
    const SplitSum split = split_sum_of_squares(theta, m, count);
    if (!split.wide) return split.sum;
    path = 2;
  }
  return wide_sum_of_squares(theta, m, count);
}

// A grid's values at most: the 4R + 1 kept, the trimming slack and one block's new values.
std::size_t grid_capacity(std::uint64_t overlap, unsigned stride_log2) {
  return static_cast<std::size_t>(4 * overlap + 1 + 2 * (kBlock >> stride_log2) + 2);
}

}  // namespace

StreamingAllan::StreamingAllan(EstimatorOptions options) : options_(options) {
  if (options_.levels_per_octave == 0) throw std::invalid_argument("levels per octave must be at least 1");
  Grid all{0, {}, 0, {}};
  all.theta.reserve(options_.overlap == kFullyOverlapping ? kBlock : grid_capacity(options_.overlap, 0));
  all.theta.push_back(0);  // theta_0
  grids_.push_back(std::move(all));
}

unsigned StreamingAllan::stride_log2_for(std::uint64_t cluster_size) const {
  if (options_.overlap == kFullyOverlapping || cluster_size < 2 * options_.overlap) return 0;
  unsigned log2 = 0;
  while ((options_.overlap << (log2 + 1)) <= cluster_size) ++log2;
  return log2;
}

void StreamingAllan::add_levels_up_to(std::uint64_t samples) {
  while (2 * next_cluster_size_ <= samples) {
    const std::uint64_t m = next_cluster_size_;
    const unsigned stride_log2 = stride_log2_for(m);
    levels_.push_back(Level{m, stride_log2, 0, 0, 0, 0, 0, 0});
    if (stride_log2 < grids_.size()) grids_[stride_log2].levels.push_back(levels_.size() - 1);
    // else: registered when its grid is created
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

// Grids of stride 2^j, j >= 1, extended to `last`; grid j is made at t = 2R 2^j (when its
// first cluster size can have a term) from grid j - 1, which then still holds every value.
void StreamingAllan::extend_grids(std::uint64_t last) {
  for (unsigned j = 1;; ++j) {
    if (j == grids_.size()) {
      if ((2 * options_.overlap << j) > last) break;
      const Grid& finer = grids_[j - 1];
      Grid grid{j, {}, (finer.first_index + 1) / 2, {}};
      grid.theta.reserve(grid_capacity(options_.overlap, j));
      for (std::size_t i = finer.first_index % 2; i < finer.theta.size(); i += 2) grid.theta.push_back(finer.theta[i]);
      for (std::size_t index = 0; index < levels_.size(); ++index) {
        if (levels_[index].stride_log2 == j) grid.levels.push_back(index);
      }
      grids_.push_back(std::move(grid));
      continue;
    }
    const Grid& all = grids_[0];
    Grid& grid = grids_[j];
    for (std::uint64_t t = grid.end_index() << j; t <= last; t += std::uint64_t{1} << j) {
      grid.theta.push_back(all.theta[t - all.first_index]);
    }
  }
}

// The level's terms at the grid's new values: t = i 2^j in [first_new, last] with t >= 2m.
void StreamingAllan::evaluate_level(const Grid& grid, Level& level, std::uint64_t first_new) {
  const unsigned j = grid.stride_log2;
  const std::uint64_t step = level.cluster_size >> j;  // m in grid values
  const std::uint64_t first = std::max((first_new + (std::uint64_t{1} << j) - 1) >> j, 2 * step);
  const std::uint64_t end = grid.end_index();
  if (first >= end) return;
  const std::int64_t* theta = grid.theta.data() - grid.first_index;  // theta[i] for grid index i
  const std::uint64_t count = end - first;
  level.sum_overlapping += sum_of_squares(theta + first, step, count, level.path, level.calls);
  level.terms_overlapping += count;
  // Non-overlapping: t a multiple of m, i.e. i a multiple of step.
  for (std::uint64_t i = (first + step - 1) / step * step; i < end; i += step) {
    level.sum_nonoverlapping += wide_sum_of_squares(theta + i, step, 1);
    ++level.terms_nonoverlapping;
  }
}

// Keep the 4R + 1 newest values (what the longest lag 2m / stride <= 4R reads), trimming in
// batches so the copy is rare.
void StreamingAllan::trim(Grid& grid) const {
  const std::uint64_t keep = 4 * options_.overlap + 1;
  if (grid.theta.size() <= keep + (kBlock >> grid.stride_log2)) return;
  const std::size_t drop = grid.theta.size() - keep;
  grid.theta.erase(grid.theta.begin(), grid.theta.begin() + static_cast<std::ptrdiff_t>(drop));
  grid.first_index += drop;
}

void StreamingAllan::process_block(const std::int64_t* values, std::size_t count) {
  const std::uint64_t first_new = samples_ + 1;
  std::vector<std::int64_t>& all = grids_[0].theta;
  for (std::size_t i = 0; i < count; ++i) {
    theta_ += values[i];
    all.push_back(theta_);
  }
  samples_ += count;
  add_levels_up_to(samples_);
  if (options_.overlap != kFullyOverlapping) extend_grids(samples_);
  for (const Grid& grid : grids_) {
    for (std::size_t index : grid.levels) evaluate_level(grid, levels_[index], first_new);
  }
  if (options_.overlap != kFullyOverlapping) {
    for (Grid& grid : grids_) trim(grid);
  }
}

void StreamingAllan::push(const std::int64_t* values, std::size_t count) {
  while (count > 0) {
    const std::size_t chunk = std::min(count, kBlock);
    process_block(values, chunk);
    blocks_.push(values, chunk);
    values += chunk;
    count -= chunk;
  }
}

std::vector<LevelEstimate> StreamingAllan::estimates() const {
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

std::size_t StreamingAllan::state_bytes() const {
  std::size_t bytes = sizeof(*this) + levels_.capacity() * sizeof(Level) + grids_.capacity() * sizeof(Grid);
  for (const Grid& grid : grids_) {
    bytes += grid.theta.capacity() * sizeof(std::int64_t) + grid.levels.capacity() * sizeof(std::size_t);
  }
  return bytes;
}

}  // namespace vimu::host::allan
