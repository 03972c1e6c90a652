#include "vimu/host/allan/segmented_allan.hpp"

#include <algorithm>

namespace vimu::host::allan {
namespace {

// Keeps the `limit` pieces that span the most samples.
void keep_longest(std::vector<BlockSeries>& kept, BlockSeries segment, std::size_t limit) {
  auto span = [](const BlockSeries& s) { return s.means.size() * s.block_length; };
  if (segment.means.size() < 2) return;
  if (kept.size() < limit) {
    kept.push_back(std::move(segment));
    return;
  }
  auto shortest = std::min_element(kept.begin(), kept.end(), [&](const auto& a, const auto& b) { return span(a) < span(b); });
  if (span(*shortest) < span(segment)) *shortest = std::move(segment);
}

}  // namespace

void merge_levels(std::vector<LevelEstimate>& into, const std::vector<LevelEstimate>& from) {
  for (const auto& level : from) {
    auto it = std::find_if(into.begin(), into.end(), [&](const auto& e) { return e.cluster_size == level.cluster_size; });
    if (it == into.end()) {
      into.push_back(level);
      continue;
    }
    auto weighted = [](double a, std::uint64_t na, double b, std::uint64_t nb) {
      return na + nb == 0 ? 0.0 : (a * static_cast<double>(na) + b * static_cast<double>(nb)) / static_cast<double>(na + nb);
    };
    it->avar_overlapping = weighted(it->avar_overlapping, it->terms_overlapping, level.avar_overlapping, level.terms_overlapping);
    it->avar_nonoverlapping =
        weighted(it->avar_nonoverlapping, it->terms_nonoverlapping, level.avar_nonoverlapping, level.terms_nonoverlapping);
    it->terms_overlapping += level.terms_overlapping;
    it->terms_nonoverlapping += level.terms_nonoverlapping;
  }
  std::sort(into.begin(), into.end(), [](const auto& a, const auto& b) { return a.cluster_size < b.cluster_size; });
}

SegmentedAllan::SegmentedAllan(std::size_t channels, EstimatorOptions options)
    : channels_(channels),
      options_(options),
      estimators_(channels, StreamingAllan(options)),
      buffers_(channels),
      merged_(channels),
      kept_(channels) {
  for (auto& b : buffers_) b.reserve(kBuffer);
}

void SegmentedAllan::flush() {
  for (std::size_t c = 0; c < channels_; ++c) {
    estimators_[c].push(buffers_[c].data(), buffers_[c].size());
    buffers_[c].clear();
  }
  open_samples_ = estimators_.empty() ? 0 : estimators_[0].samples();
}

void SegmentedAllan::end_segment() {
  flush();
  if (open_samples_ == 0) return;
  for (std::size_t c = 0; c < channels_; ++c) {
    merge_levels(merged_[c], estimators_[c].estimates());
    keep_longest(kept_[c], block_series(estimators_[c].block_means(), 1.0), kMaxSegments);
    estimators_[c] = StreamingAllan(options_);
  }
  open_samples_ = 0;
  ++segments_;
}

std::vector<LevelEstimate> SegmentedAllan::levels(std::size_t channel) {
  flush();
  std::vector<LevelEstimate> out = merged_[channel];
  if (open_samples_ > 0) merge_levels(out, estimators_[channel].estimates());
  return out;
}

std::vector<BlockSeries> SegmentedAllan::blocks(std::size_t channel, double scale) {
  flush();
  std::vector<BlockSeries> out = kept_[channel];
  if (open_samples_ > 0) keep_longest(out, block_series(estimators_[channel].block_means(), 1.0), kMaxSegments);
  for (BlockSeries& s : out) {
    for (double& m : s.means) m *= scale;
  }
  return out;
}

std::size_t SegmentedAllan::state_bytes() const {
  std::size_t bytes = sizeof(*this);
  for (std::size_t c = 0; c < channels_; ++c) {
    bytes += estimators_[c].state_bytes() + buffers_[c].capacity() * sizeof(std::int64_t) + merged_[c].capacity() * sizeof(LevelEstimate);
    for (const auto& s : kept_[c]) bytes += s.means.capacity() * sizeof(double);
  }
  return bytes;
}

}  // namespace vimu::host::allan
