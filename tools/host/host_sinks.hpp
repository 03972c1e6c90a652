#pragma once
// The status sinks `vimu host` wires to the daemon library: JSON lines (nlohmann-json; a
// file, synced every status, or stdout), the live view on a TTY (every node, redrawn in
// place), the Prometheus endpoint, and alarm events on stderr.
#include <cstdio>
#include <memory>
#include <string>

#include "vimu/drivers/http/metrics_server.hpp"
#include "vimu/host/daemon/status.hpp"
#include "vimu/host/logging/durable_log.hpp"

namespace vimu::tools {

class JsonLinesSink final : public host::daemon::StatusSink {
 public:
  // `path` "-" writes to stdout; otherwise a durable file (fsync'ed at every status).
  explicit JsonLinesSink(const std::string& path);
  void publish(const host::daemon::HostStatus& status) override;
  void close();

 private:
  std::unique_ptr<host::logging::DurableLog> file_;
  std::FILE* stdout_ = nullptr;
};

class LiveViewSink final : public host::daemon::StatusSink {
 public:
  void publish(const host::daemon::HostStatus& status) override;

 private:
  std::size_t lines_shown_ = 0;
};

class MetricsSink final : public host::daemon::StatusSink {
 public:
  MetricsSink(const std::string& address, int port) : server_(address, port) {}
  void publish(const host::daemon::HostStatus& status) override;

 private:
  drivers::http::MetricsServer server_;
};

class AlarmLogSink final : public host::daemon::StatusSink {
 public:
  void publish(const host::daemon::HostStatus& status) override;
};

// One status line per node (and one per alarm event) as JSON, without trailing newlines.
std::string node_status_json(const host::daemon::HostStatus& status, const host::daemon::NodeStatus& node);
std::string alarm_event_json(const host::daemon::AlarmEvent& event);

}  // namespace vimu::tools
