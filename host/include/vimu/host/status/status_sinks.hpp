#pragma once
// Status sinks for the daemon (host/daemon): JSON lines (nlohmann-json; a file, synced every
// status, or stdout), the live view on a terminal (every node, redrawn in place on stderr),
// and alarm events on stderr. Each publish costs one text of the status; the JSON file one
// write and one fsync.
#include <cstdio>
#include <memory>
#include <string>

#include "vimu/host/daemon/status.hpp"
#include "vimu/host/logging/durable_log.hpp"

namespace vimu::host::status {

class JsonLinesSink final : public daemon::StatusSink {
 public:
  // `path` "-" writes to stdout; otherwise a durable file (fsync'ed at every status). Throws
  // std::runtime_error naming the file when it cannot be created or written.
  explicit JsonLinesSink(const std::string& path);
  void publish(const daemon::HostStatus& status) override;
  void close();

 private:
  std::unique_ptr<logging::DurableLog> file_;
  std::FILE* stdout_ = nullptr;
};

class LiveViewSink final : public daemon::StatusSink {
 public:
  void publish(const daemon::HostStatus& status) override;

 private:
  std::size_t lines_shown_ = 0;
};

class AlarmLogSink final : public daemon::StatusSink {
 public:
  void publish(const daemon::HostStatus& status) override;
};

// One status line per node (and one per alarm event) as JSON, without trailing newlines.
std::string node_status_json(const daemon::HostStatus& status, const daemon::NodeStatus& node);
std::string alarm_event_json(const daemon::AlarmEvent& event);

}  // namespace vimu::host::status
