#pragma once
// Real-time pacing for the emulator's tick loop: sample k is due at t0 + k / rate on
// CLOCK_MONOTONIC, waited for with clock_nanosleep(TIMER_ABSTIME), so the stream never
// drifts; a late tick is run at once (caught up) and counted. Lateness (wake-up minus due
// time) goes into a fixed-size histogram for p50/p99/p99.9/max. Also the optional
// SCHED_FIFO priority and mlockall, with a message saying what was granted.
#include <array>
#include <cstdint>
#include <string>

namespace vimu::drivers::realtime {

class TickClock {
 public:
  // spin_ns: sleep until this long before the due time, then poll the clock (trades a
  // little CPU for wake-up jitter: the kernel's wake-up latency is tens of microseconds).
  TickClock(std::uint32_t rate_hz, std::int64_t start_monotonic_ns, std::int64_t spin_ns = 0);
  // Due time of tick k (exact: k * 1e9 / rate in 128 bits, no accumulated rounding).
  std::int64_t due_ns(std::uint64_t tick) const;
  // Sleeps until tick k is due (returns at once when already late); returns the lateness.
  std::int64_t wait_for(std::uint64_t tick) const;
  std::uint32_t rate_hz() const { return rate_hz_; }
  std::int64_t start_ns() const { return start_ns_; }

 private:
  std::uint32_t rate_hz_;
  std::int64_t start_ns_;
  std::int64_t spin_ns_;
};

// Lateness histogram: 1 us bins up to kBins us, then one overflow bin; max kept exactly.
class LatenessHistogram {
 public:
  static constexpr std::size_t kBins = 20000;  // 20 ms
  void add(std::int64_t lateness_ns);
  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_ns_; }
  // Upper edge of the bin holding the q-quantile, in ns (the max if it lies in the overflow).
  std::int64_t quantile_ns(double q) const;
  std::uint64_t above_ns(std::int64_t threshold_ns) const;  // ticks later than the threshold (bin resolution)

 private:
  std::array<std::uint64_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

// Each returns a one-line description of what was granted or why not (never throws).
std::string request_fifo_priority(int priority);
std::string lock_memory();
// Linux delays timer wake-ups by up to 50 us by default (timer slack) to batch them; a tick
// loop wants 1 ns. Applies to the calling thread.
std::string minimize_timer_slack();

}  // namespace vimu::drivers::realtime
