#pragma once
// Allan estimates of a multi-channel series that comes in pieces (gap-free segments between
// lost samples, or still runs between motion): one streaming estimator per channel for the
// piece in progress; a finished piece is merged level by level (weighted by its term counts,
// so no cluster ever spans two pieces) and the block means of the longest kMaxSegments pieces
// kept for the likelihood of K. `vimu allan` and the daemon's noise monitor both use it, so a
// record and a live stream are split the same way.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/noise_fit.hpp"
#include "vimu/host/allan/streaming_allan.hpp"

namespace vimu::host::allan {

// Adds one piece's estimates into a running merge (weighted by their term counts).
void merge_levels(std::vector<LevelEstimate>& into, const std::vector<LevelEstimate>& from);

class SegmentedAllan {
 public:
  static constexpr std::size_t kMaxSegments = 16;
  static constexpr std::size_t kBuffer = 4096;  // samples per channel pushed at once

  SegmentedAllan(std::size_t channels, EstimatorOptions options = {});

  void push(const std::int64_t* values) {  // one value per channel
    for (std::size_t c = 0; c < channels_; ++c) buffers_[c].push_back(values[c]);
    ++samples_;
    if (buffers_[0].size() == kBuffer) flush();
  }
  void end_segment();  // the piece in progress is finished (no-op when it is empty)

  std::size_t channels() const { return channels_; }
  std::uint64_t samples() const { return samples_; }
  std::uint64_t segments() const { return segments_ + (open_samples_ > 0 || !buffers_[0].empty() ? 1 : 0); }
  // Merged levels of every piece, the one in progress included (it stays open).
  std::vector<LevelEstimate> levels(std::size_t channel);
  // Block means (times `scale`: SI) of the longest pieces, the one in progress included.
  std::vector<BlockSeries> blocks(std::size_t channel, double scale);
  std::size_t state_bytes() const;

 private:
  void flush();

  std::size_t channels_;
  EstimatorOptions options_;
  std::vector<StreamingAllan> estimators_;
  std::vector<std::vector<std::int64_t>> buffers_;
  std::vector<std::vector<LevelEstimate>> merged_;
  std::vector<std::vector<BlockSeries>> kept_;  // raw units
  std::uint64_t samples_ = 0, open_samples_ = 0, segments_ = 0;
};

}  // namespace vimu::host::allan
