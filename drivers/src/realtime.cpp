#include "vimu/drivers/realtime.hpp"

#include <sched.h>
#include <sys/prctl.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace vimu::drivers::realtime {

TickClock::TickClock(std::uint32_t rate_hz, std::int64_t start_monotonic_ns, std::int64_t spin_ns)
    : rate_hz_(rate_hz == 0 ? 1 : rate_hz), start_ns_(start_monotonic_ns), spin_ns_(std::max<std::int64_t>(0, spin_ns)) {}

std::int64_t TickClock::due_ns(std::uint64_t tick) const {
  __extension__ typedef unsigned __int128 Wide;
  return start_ns_ + static_cast<std::int64_t>(static_cast<Wide>(tick) * 1000000000U / rate_hz_);
}

std::int64_t TickClock::wait_for(std::uint64_t tick) const {
  auto now_ns = [] {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
  };
  const std::int64_t due = due_ns(tick);
  const std::int64_t wake = due - spin_ns_;
  if (now_ns() < wake) {
    const timespec target{static_cast<time_t>(wake / 1000000000), static_cast<long>(wake % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr) == EINTR) {
    }
  }
  std::int64_t now = now_ns();
  while (now < due) now = now_ns();
  return now - due;
}

void LatenessHistogram::add(std::int64_t lateness_ns) {
  const std::int64_t clamped = std::max<std::int64_t>(0, lateness_ns);
  const auto bin = std::min<std::uint64_t>(static_cast<std::uint64_t>(clamped / 1000), kBins);
  ++bins_[bin];
  ++count_;
  max_ns_ = std::max(max_ns_, clamped);
}

std::int64_t LatenessHistogram::quantile_ns(double q) const {
  if (count_ == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::max(1.0, q * static_cast<double>(count_) + 0.5));
  std::uint64_t seen = 0;
  for (std::size_t bin = 0; bin < kBins; ++bin) {
    seen += bins_[bin];
    if (seen >= rank) return std::min<std::int64_t>(static_cast<std::int64_t>(bin + 1) * 1000, max_ns_);
  }
  return max_ns_;
}

std::uint64_t LatenessHistogram::above_ns(std::int64_t threshold_ns) const {
  std::uint64_t total = 0;
  const auto first = static_cast<std::size_t>(std::clamp<std::int64_t>(threshold_ns / 1000 + 1, 0, kBins));
  for (std::size_t bin = first; bin <= kBins; ++bin) total += bins_[bin];
  return total;
}

std::string request_fifo_priority(int priority) {
  sched_param parameter{};
  parameter.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &parameter) == 0) return "SCHED_FIFO priority " + std::to_string(priority);
  return "SCHED_FIFO not granted (" + std::string(std::strerror(errno)) +
         "): running with normal priority; grant CAP_SYS_NICE or an rtprio limit for tighter timing";
}

std::string lock_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return "memory locked (mlockall)";
  return "mlockall not granted (" + std::string(std::strerror(errno)) + "): pages may be swapped or faulted in late";
}

std::string minimize_timer_slack() {
  if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0) return "timer slack 1 ns";
  return "timer slack unchanged (" + std::string(std::strerror(errno)) + ")";
}

}  // namespace vimu::drivers::realtime
