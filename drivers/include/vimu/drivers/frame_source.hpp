#pragma once
// Receiving frames from a link, for `vimu host` and anything else that listens: SocketCAN
// (kernel receive timestamps; error frames counted; an interface that goes down is reopened),
// a serial tty or pty (COBS packets; a hang-up is survived by reopening with backoff unless
// asked to stop, and the packet it tore is discarded), or a candump -L log (its timestamps are the receive times; error and remote
// frames are counted; a torn last line is counted and skipped, a malformed line stops with
// file:line).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "vimu/drivers/link_spec.hpp"
#include "vimu/protocol/can_frame.hpp"

namespace vimu::drivers {

struct SourceCounters {
  std::uint64_t reconnects = 0, hangups = 0, error_frames = 0, interface_down = 0, torn_lines = 0;
  std::uint64_t remote_frames = 0;  // RTR frames: no data, counted and dropped
};

class FrameSource {
 public:
  using Sink = std::function<void(const protocol::CanFrame& frame, std::int64_t receive_time_ns)>;
  virtual ~FrameSource() = default;
  // Waits up to timeout_ms for frames and hands each to `sink`; false at the end of the stream.
  virtual bool poll(int timeout_ms, const Sink& sink) = 0;
  virtual std::string interface_name() const = 0;
  const SourceCounters& counters() const { return counters_; }

 protected:
  SourceCounters counters_;
};

struct SourceOptions {
  bool exit_on_hangup = false;  // serial: end the stream when the other side hangs up
};

// Throws std::runtime_error naming the link and the reason; `pty` cannot be read from.
std::unique_ptr<FrameSource> open_frame_source(const LinkSpec& spec, const SourceOptions& options = {});

}  // namespace vimu::drivers
