// The whole daemon pipeline in-process (vimu::host::daemon::HostDaemon, linking vimu::host):
// two nodes' frames in, every node reported to a status sink.
#include <cstdint>
#include <cstdio>

#include "consumer_frames.hpp"
#include "vimu/host/daemon/host_daemon.hpp"

namespace {

struct CountingSink final : vimu::host::daemon::StatusSink {
  std::size_t nodes = 0;
  std::uint64_t samples = 0;
  void publish(const vimu::host::daemon::HostStatus& status) override {
    nodes = status.nodes.size();
    samples = 0;
    for (const auto& n : status.nodes) samples += n.samples;
  }
};

}  // namespace

int main() {
  vimu::host::daemon::DaemonSettings settings;  // no log_dir: no files
  settings.receiver.bus.fallback_info = consumer::scales();
  vimu::host::daemon::HostDaemon daemon(settings);
  CountingSink sink;
  daemon.add_sink(&sink);
  for (std::uint8_t node : {0, 5}) consumer::send_samples(node, 400, [&](const auto& frame, std::int64_t t) { daemon.push(frame, t); });
  daemon.finish(0, 0, {});
  std::printf("daemon: %zu nodes, %llu samples\n", sink.nodes, static_cast<unsigned long long>(sink.samples));
  return sink.nodes == 2 && sink.samples == 800 ? 0 : 1;
}
