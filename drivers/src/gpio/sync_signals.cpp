#include "vimu/drivers/gpio/sync_signals.hpp"

#include <algorithm>

#include "vimu/drivers/frame_link.hpp"

namespace vimu::drivers::gpio {

SyncSignals::SyncSignals(OutputLine* data_ready, PulseSpec data_ready_spec, OutputLine* camera, PulseSpec camera_spec, InputLine* sync_in,
                         std::uint32_t rate_hz, std::int64_t start_ns, NowFunction now)
    : data_ready_(data_ready),
      data_ready_spec_(data_ready_spec),
      camera_(camera),
      camera_spec_(camera_spec),
      sync_in_(sync_in),
      rate_hz_(rate_hz == 0 ? 1 : rate_hz),
      start_ns_(start_ns),
      now_(now != nullptr ? now : monotonic_ns) {
  if (data_ready_ != nullptr) data_ready_->set(false);
  if (camera_ != nullptr) camera_->set(false);
  if (camera_spec_.divider == 0) camera_spec_.divider = 1;
}

std::uint64_t SyncSignals::nearest_sample(std::int64_t edge_ns) const {
  __extension__ typedef __int128 Wide;
  const Wide offset = static_cast<Wide>(edge_ns - start_ns_) * rate_hz_;
  if (offset <= 0) return 0;
  return static_cast<std::uint64_t>((offset + 500000000) / 1000000000);  // round to nearest
}

bool SyncSignals::take_sync_flag(std::uint64_t k, SyncMark& mark) {
  if (sync_in_ == nullptr) return false;
  // Read only what fits: the rest waits in the line's kernel queue.
  std::array<EdgeEvent, kPendingEdges> fresh{};
  const std::size_t count = sync_in_->read_pending(fresh.data(), kPendingEdges - pending_count_);
  for (std::size_t i = 0; i < count; ++i) {
    if (!fresh[i].rising) continue;
    ++counters_.sync_edges;
    pending_[pending_count_++] = fresh[i];
  }
  // The oldest pending edge whose nearest sample is k or earlier flags sample k; one flag
  // per sample (the status bit is one bit), later edges wait for the next samples.
  for (std::size_t i = 0; i < pending_count_; ++i) {
    const std::uint64_t nearest = nearest_sample(pending_[i].timestamp_ns);
    if (nearest > k) continue;
    mark = {pending_[i].timestamp_ns, k, nearest < k};
    ++(nearest < k ? counters_.sync_flagged_late : counters_.sync_flagged_nearest);
    std::copy(pending_.begin() + static_cast<std::ptrdiff_t>(i + 1), pending_.begin() + static_cast<std::ptrdiff_t>(pending_count_),
              pending_.begin() + static_cast<std::ptrdiff_t>(i));
    --pending_count_;
    return true;
  }
  return false;
}

void SyncSignals::pulse(std::uint64_t k) {
  const bool camera = camera_ != nullptr && k % camera_spec_.divider == 0;
  if (data_ready_ == nullptr && !camera) return;
  const std::int64_t start = now_();
  if (data_ready_ != nullptr) data_ready_->set(true);
  if (camera) camera_->set(true);
  // Lower each line once its width has passed (polling: widths are microseconds).
  bool data_ready_high = data_ready_ != nullptr, camera_high = camera;
  while (data_ready_high || camera_high) {
    const std::int64_t elapsed = now_() - start;
    if (data_ready_high && elapsed >= data_ready_spec_.width_ns) {
      data_ready_->set(false);
      data_ready_high = false;
      ++counters_.data_ready_pulses;
    }
    if (camera_high && elapsed >= camera_spec_.width_ns) {
      camera_->set(false);
      camera_high = false;
      ++counters_.camera_triggers;
    }
  }
}

}  // namespace vimu::drivers::gpio
