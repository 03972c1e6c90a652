#pragma once
// Marks each sample of a multi-channel IMU series still or moving, and passes the still ones
// on in still runs (segments), so that the full Allan fit sees the sensor's noise and not
// its motion.
//
// The test (a GLRT of "the signal is constant", in the spirit of Skog et al.'s SHOE, but
// free of the unknown gravity direction and biases): the series is cut into blocks of
// block_s (and blocks 10x, 100x ... longer, `scales` of them, for slow motion); for every
// pair of neighbouring blocks of a scale,
//   T = sum over channels of (mean_j - mean_(j-1))^2 / (2 v),
// v the Allan variance at that block length of the still sensor. Under the null T is
// chi-squared with one degree of freedom per channel; a pair above the (1 - false_alarm)
// quantile marks both blocks, and one base block either side, moving.
// v comes from the current noise estimate, not from constants: the white noise from the
// differences (DifferenceNoise, valid while moving) times a learned ratio of the still
// Allan variance to it (pairs inside confirmed still runs teach it; bounded to [1, max_noise_ratio]).
// Still runs shorter than min_still_s between motion are dropped (counted moving); a piece
// that never moves is passed on whole, whatever its length.
//
// Decisions lag by 2 blocks of the longest scale (2 s by default); state is bounded (a ring of
// blocks, state_bytes()).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <vector>

#include "vimu/host/motion/difference_noise.hpp"

namespace vimu::host::motion {

struct StillOptions {
  bool detect = true;          // false: every sample is still (a record known to be static)
  double block_s = 0.1;        // the base block
  unsigned scales = 2;         // block lengths block_s x 10^i, i < scales
  double false_alarm = 1e-9;   // per pair of blocks, for still Gaussian noise
  double min_still_s = 2.0;    // still runs between motion shorter than this are dropped
  double max_noise_ratio = 9;  // learned still AVAR / white AVAR at most this
};

class StillDetector {
 public:
  // One value per channel, and the sample's index among all samples pushed (from 0).
  using StillSample = std::function<void(const std::int64_t* values, std::uint64_t index)>;
  using StillRunEnd = std::function<void()>;
  // `rounding_variance` per channel (integer units^2) for the DifferenceNoise estimators.
  StillDetector(std::size_t channels, double rate_hz, const std::vector<double>& rounding_variance, StillOptions options,
                StillSample on_still, StillRunEnd on_run_end);

  void push(const std::int64_t* values);
  void gap();     // samples were lost: nothing is compared or differenced across
  void finish();  // the end: decides every pending sample

  std::uint64_t still_samples() const { return still_samples_; }
  std::uint64_t moving_samples() const { return moving_samples_; }
  std::uint64_t samples() const { return samples_; }
  std::uint64_t still_runs() const { return still_runs_; }
  bool moving_now() const { return last_moving_; }  // the latest decided block
  const DifferenceNoise& difference_noise(std::size_t channel) const { return noise_[channel]; }
  std::size_t block_samples() const { return block_; }
  std::size_t state_bytes() const;

 private:
  // A pair under the learning threshold, waiting for its blocks' verdict.
  struct PendingPair {
    std::uint64_t first_block = 0, last_block = 0;
    std::vector<double> shares;  // per channel d^2 / (2 floor); < 0: channel inactive
  };
  static constexpr std::size_t kMaxPendingPairs = 64;
  struct Scale {
    std::uint64_t blocks_per = 1;  // base blocks per block of this scale
    std::uint64_t filled = 0;      // base blocks in the current one
    std::vector<double> sum, previous_mean, ratio;
    bool has_previous = false;
    std::uint64_t learned = 0;
    std::deque<PendingPair> pending;
  };
  std::int64_t* slot(std::uint64_t block) { return &ring_[(block % capacity_) * block_ * channels_]; }
  void complete_block();
  void test_scale(Scale& scale, std::uint64_t last_base_block);
  void decide(std::uint64_t block, std::size_t samples);
  void learn_up_to(std::uint64_t block, bool still_run);
  void emit(std::uint64_t block, std::size_t samples);
  void drop_held();
  void end_piece();

  std::size_t channels_;
  StillOptions options_;
  StillSample on_still_;
  StillRunEnd on_run_end_;
  std::vector<DifferenceNoise> noise_;
  std::size_t block_ = 1;         // samples per base block
  std::uint64_t lag_blocks_ = 0;  // a block is decided this many blocks after it completes
  std::uint64_t min_run_blocks_ = 1;
  std::uint64_t capacity_ = 1;  // ring capacity, blocks
  std::vector<std::int64_t> ring_;
  std::vector<char> moving_;         // per ring slot
  std::vector<double> thresholds_;   // by active channel count
  std::vector<double> learn_below_;  // pairs under this teach the ratio, by active channel count
  std::vector<Scale> scales_;
  std::vector<double> block_sum_;
  std::uint64_t completed_ = 0;  // base blocks completed in this piece
  std::size_t filled_ = 0;       // samples in the block being filled
  std::uint64_t decided_ = 0;    // next block to decide
  bool flag_next_ = false;       // the block after the last completed one is moving
  // The still run in progress: confirmed (being passed on) or held (shorter than the minimum).
  bool run_confirmed_ = false;
  std::uint64_t confirmed_start_ = 0;
  std::uint64_t run_start_ = 0, run_blocks_ = 0, run_samples_ = 0;
  bool piece_moved_ = false;
  bool last_moving_ = false;
  std::uint64_t samples_ = 0, still_samples_ = 0, moving_samples_ = 0, still_runs_ = 0;
  std::uint64_t piece_start_ = 0;  // index of the piece's first sample
};

}  // namespace vimu::host::motion
