#pragma once
// A candump -L log as a link: one line per frame, "(seconds.micros) IFACE ID#DATA" (FD as
// ID##<flags><data>), replayable with canplayer. Write errors (a full disk) throw with the
// file name and the reason; nothing is dropped silently.
#include <cstdio>
#include <string>

#include "vimu/drivers/frame_link.hpp"

namespace vimu::drivers::candump {

class LogWriter final : public FrameLink {
 public:
  // path "-" writes to stdout.
  LogWriter(const std::string& path, std::string interface_name);
  ~LogWriter() override;
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  SendResult send(const protocol::CanFrame& frame, std::int64_t timestamp_ns, std::int64_t deadline_ns) override;
  bool flush(std::int64_t deadline_ns) override;
  const LinkCounters& counters() const override { return counters_; }
  std::string describe() const override { return "candump log " + path_; }
  // Flushes and closes, throwing on a write error (the destructor cannot report it).
  void close();

 private:
  void fail(const char* what);

  std::string path_;
  std::string interface_;
  std::FILE* file_ = nullptr;
  bool owns_file_ = false;
  LinkCounters counters_;
};

}  // namespace vimu::drivers::candump
