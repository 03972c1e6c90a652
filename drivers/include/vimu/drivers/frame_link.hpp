#pragma once
// A link puts vimu frames on a wire: SocketCAN (classic or FD), a serial port or pty (COBS
// packets), or a candump -L log. The emulator's tick loop calls send() once per frame with a
// deadline on CLOCK_MONOTONIC; no link blocks past it: a frame that cannot go out in time is
// dropped and counted, never silently lost. Links throw std::runtime_error (naming the
// device and the reason) only when opening, or for a failure that ends the stream (a full
// disk); everything recoverable is counted.
#include <cstdint>
#include <string>

#include "vimu/protocol/can_frame.hpp"

namespace vimu::drivers {

enum class SendResult : std::uint8_t {
  Sent,
  Dropped,  // the link stayed busy (full queue or buffer) until the deadline, or is down
};

struct LinkCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t bytes_sent = 0;      // on the wire (serial) or data bytes (CAN)
  std::uint64_t frames_dropped = 0;  // not sent by the deadline
  std::uint64_t busy_retries = 0;    // ENOBUFS / EAGAIN waits that later succeeded or timed out
  std::uint64_t interface_down = 0;  // sends refused because the interface was down
  std::uint64_t reopened = 0;        // successful reopen after the interface came back
};

class FrameLink {
 public:
  virtual ~FrameLink() = default;
  // `timestamp_ns`: the frame's time on CLOCK_REALTIME (used by logs; buses ignore it).
  virtual SendResult send(const protocol::CanFrame& frame, std::int64_t timestamp_ns, std::int64_t deadline_ns) = 0;
  // Push out anything buffered, waiting at most until `deadline_ns`; true when empty.
  virtual bool flush(std::int64_t deadline_ns) = 0;
  virtual const LinkCounters& counters() const = 0;
  virtual std::string describe() const = 0;
};

// CLOCK_MONOTONIC and CLOCK_REALTIME in nanoseconds.
std::int64_t monotonic_ns();
std::int64_t realtime_ns();

}  // namespace vimu::drivers
