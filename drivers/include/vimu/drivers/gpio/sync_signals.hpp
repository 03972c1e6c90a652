#pragma once
// The emulator's sync signals on GPIO lines, driven from the tick loop:
// - data-ready: a pulse of width_ns after every sample goes out (real parts: ICM-42688
//   100 us or 8 us);
// - camera trigger: a pulse on every divider-th sample (sample 0, divider, 2 divider, ...);
// - sync-in: rising edges, timestamped by the kernel, each flagged in one sample: the
//   nearest one when it has not gone out yet, otherwise the next (counted as late).
//   An edge at time e is nearest to sample round((e - t0) rate). Edges that belong to a
//   later sample wait in a fixed queue of kPendingEdges; beyond that they stay in the
//   line's kernel queue until there is room.
#include <array>
#include <cstdint>

#include "vimu/drivers/gpio/gpio_line.hpp"

namespace vimu::drivers::gpio {

struct PulseSpec {
  std::int64_t width_ns = 8000;
  std::uint32_t divider = 1;  // camera trigger: every divider-th sample
};

struct SyncCounters {
  std::uint64_t data_ready_pulses = 0;
  std::uint64_t camera_triggers = 0;
  std::uint64_t sync_edges = 0;  // rising edges read
  std::uint64_t sync_flagged_nearest = 0;
  std::uint64_t sync_flagged_late = 0;  // nearest sample had already gone out: flagged the next
};

// Where a flagged edge went (for logs): its time and the sample that carries it.
struct SyncMark {
  std::int64_t edge_ns = 0;
  std::uint64_t sample = 0;
  bool late = false;
};

class SyncSignals {
 public:
  static constexpr std::size_t kPendingEdges = 16;
  using NowFunction = std::int64_t (*)();

  // Any line may be null (not used). `start_ns`: due time of sample 0; now: the clock the
  // edges are stamped with (CLOCK_MONOTONIC by default).
  SyncSignals(OutputLine* data_ready, PulseSpec data_ready_spec, OutputLine* camera, PulseSpec camera_spec, InputLine* sync_in,
              std::uint32_t rate_hz, std::int64_t start_ns, NowFunction now = nullptr);

  // Before sample k is produced: whether a sync-in edge flags it; `mark` says which edge.
  bool take_sync_flag(std::uint64_t k, SyncMark& mark);
  // After sample k went out: data-ready (and camera) pulses; returns when they are low again.
  void pulse(std::uint64_t k);
  const SyncCounters& counters() const { return counters_; }

 private:
  std::uint64_t nearest_sample(std::int64_t edge_ns) const;

  OutputLine* data_ready_;
  PulseSpec data_ready_spec_;
  OutputLine* camera_;
  PulseSpec camera_spec_;
  InputLine* sync_in_;
  std::uint32_t rate_hz_;
  std::int64_t start_ns_;
  NowFunction now_;
  std::array<EdgeEvent, kPendingEdges> pending_{};
  std::size_t pending_count_ = 0;
  SyncCounters counters_;
};

}  // namespace vimu::drivers::gpio
