#pragma once
// Finds lone spikes (bursts of up to 3 samples) in a multi-channel integer series and keeps
// them out of what follows, so that one wild sample does not stand in for the noise: a sample
// is an outlier when it lies further than threshold_sigmas from the median of the 7 samples
// around it (a Hampel filter) on any channel, sigma the robust noise scale of its block of
// block_samples (the median absolute first difference / (0.6745 sqrt 2); where that is 0, a
// record on a grid coarser than its noise, the grid step; at least the channel's floor). The median of 7 follows any motion a 7-sample
// window resolves, and the scale, from differences, grows with the motion, so motion is no outlier; a Gaussian sample passes 10 sigmas once
// in 1e23.
//
// Rows pass on in order with their index, an outlier's far channels replaced by that median
// (the series stays whole: a split would cost the longest taus). Holds block_samples + 6 rows;
// cost per row per channel one median of 7 and, per block, one selection over it.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace vimu::host::motion {

struct OutlierOptions {
  double threshold_sigmas = 10;
  std::size_t block_samples = 4096;
};

struct Outlier {
  std::uint64_t index = 0;   // among the rows pushed, from 0
  std::size_t channel = 0;   // the channel furthest out
  double sigmas = 0;         // its distance from the median of 7, in its block's sigma
  std::size_t channels = 0;  // channels beyond the threshold (each replaced)
};

class OutlierScreen {
 public:
  using Pass = std::function<void(const std::int64_t* values, std::uint64_t index)>;
  using Found = std::function<void(const Outlier& outlier)>;
  // `floor` per channel: the least sigma in integer units (the record's resolution).
  OutlierScreen(std::size_t channels, const std::vector<double>& floor, OutlierOptions options, Pass pass, Found found);

  void push(const std::int64_t* values);
  void gap();     // the series breaks here: its pending rows are judged without what follows
  void finish();  // the end: every pending row judged and passed on

  std::uint64_t outliers() const { return outliers_; }

 private:
  static constexpr std::size_t kHalfWindow = 3;
  const std::int64_t* row(std::size_t i) const { return &rows_[i * channels_]; }
  void judge(std::size_t end);
  double block_sigma(std::size_t channel, std::size_t first, std::size_t end) const;
  bool may_be_outlier(std::size_t channel, std::size_t i) const;
  bool calm(std::size_t channel, std::size_t end) const;
  std::int64_t window_median(std::size_t channel, std::size_t i) const;

  std::size_t channels_;
  std::vector<double> floor_;
  OutlierOptions options_;
  Pass pass_;
  Found found_;
  std::vector<std::int64_t> rows_;  // the piece's rows from first_index_ on, row-major
  std::size_t judged_ = 0;          // rows_ before this are judged (kept as context)
  std::uint64_t first_index_ = 0;   // index of rows_'s first row
  std::uint64_t pushed_ = 0, outliers_ = 0;
  std::vector<std::int64_t> repaired_;         // the row passed on
  std::vector<double> sigma_;                  // per channel, of the block being judged
  std::vector<bool> calm_;                     // per channel: no full-window row of the block can be flagged
  mutable std::vector<std::int64_t> scratch_;  // |differences| of one block
};

}  // namespace vimu::host::motion
