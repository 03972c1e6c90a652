#pragma once
// Runs the noise fits of every node on one worker thread from snapshots, so that receiving
// never waits for them (a synchronous fit held the receive loop for a good part of a second:
// send-to-decode p99 went from 325 ms to 2 ms when this moved off it, docs/host.md).
#include <future>
#include <optional>
#include <vector>

#include "vimu/host/daemon/noise_monitor.hpp"

namespace vimu::host::daemon {

struct NodeFits {
  std::uint8_t node = 0;
  ChannelFits fits;
};

class FitScheduler {
 public:
  FitScheduler() = default;
  FitScheduler(const FitScheduler&) = delete;
  FitScheduler& operator=(const FitScheduler&) = delete;
  ~FitScheduler();

  bool busy() const { return pending_.valid(); }
  // Starts fitting these snapshots (false, and nothing started, while a fit is running).
  bool start(std::vector<NoiseSnapshot> snapshots);
  // The results when done (or at once with wait); nothing while running or idle.
  std::optional<std::vector<NodeFits>> take(bool wait);

 private:
  std::future<std::vector<NodeFits>> pending_;
};

}  // namespace vimu::host::daemon
