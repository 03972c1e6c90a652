#include "vimu/host/daemon/fit_scheduler.hpp"

#include <chrono>

namespace vimu::host::daemon {

FitScheduler::~FitScheduler() {
  if (pending_.valid()) pending_.wait();
}

bool FitScheduler::start(std::vector<NoiseSnapshot> snapshots) {
  if (pending_.valid() || snapshots.empty()) return false;
  pending_ = std::async(std::launch::async, [snapshots = std::move(snapshots)] {
    std::vector<NodeFits> results;
    for (const NoiseSnapshot& snapshot : snapshots) results.push_back({snapshot.node, NoiseMonitor::fit(snapshot)});
    return results;
  });
  return true;
}

std::optional<std::vector<NodeFits>> FitScheduler::take(bool wait) {
  if (!pending_.valid()) return std::nullopt;
  if (!wait && pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
  return pending_.get();
}

}  // namespace vimu::host::daemon
