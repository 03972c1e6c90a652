#pragma once
// SocketCAN CAN_RAW links: classic CAN, or CAN FD (CAN_RAW_FD_FRAMES; the interface MTU
// must be 72). Sending never blocks the tick loop past its deadline: on ENOBUFS (the
// interface's transmit queue is full) it polls for room and retries until the deadline,
// then drops and counts the frame. An interface that goes down (ENETDOWN, ENXIO, ENODEV)
// is reopened at most every kReopenIntervalNs, counted. Receiving applies kernel filters by
// node id, takes kernel receive timestamps (SO_TIMESTAMPING software/hardware, falling back
// to SO_TIMESTAMP), and reports error frames.
#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "vimu/drivers/frame_link.hpp"

namespace vimu::drivers::socketcan {

inline constexpr std::int64_t kReopenIntervalNs = 100'000'000;

struct Options {
  std::string interface = "vcan0";
  bool fd = false;                 // CAN FD frames
  std::uint16_t node_mask = 0;     // receive: only these nodes' ids (bit n = node n); 0 = all frames
  std::uint16_t bus_base = 0x100;  // receive filters: vimu ids are base + 16 node + kind
  bool error_frames = true;        // receive: CAN error frames
  bool loopback = true;            // other sockets on this host see our frames (default in Linux)
  // Receive buffer asked for (SO_RCVBUFFORCE when permitted, else SO_RCVBUF up to rmem_max):
  // the default ~200 KB holds ~0.1 s of four nodes, so a receiver held up that long lost frames.
  int receive_buffer_bytes = 4 << 20;
  // Stands in for ::write (tests: vcan has no transmit queue, so ENOBUFS must be injected).
  using WriteFunction = ssize_t (*)(int fd, const void* data, std::size_t size);
  WriteFunction write_function = nullptr;
};

enum class TimestampSource : std::uint8_t { None, Software, Hardware, Legacy };
const char* timestamp_source_name(TimestampSource source);

struct Received {
  protocol::CanFrame frame;
  bool error_frame = false;
  std::uint32_t error_class = 0;  // CAN_ERR_* bits of an error frame
  std::int64_t timestamp_ns = 0;  // CLOCK_REALTIME of reception (kernel), or 0
  TimestampSource source = TimestampSource::None;
};

enum class ReceiveStatus : std::uint8_t { Frame, Timeout, InterfaceDown };

class SocketCanLink final : public FrameLink {
 public:
  // Throws naming the interface: no CAN in this kernel, no such interface, MTU too small for FD.
  explicit SocketCanLink(Options options);
  ~SocketCanLink() override;
  SocketCanLink(const SocketCanLink&) = delete;
  SocketCanLink& operator=(const SocketCanLink&) = delete;

  SendResult send(const protocol::CanFrame& frame, std::int64_t timestamp_ns, std::int64_t deadline_ns) override;
  bool flush(std::int64_t) override { return true; }
  const LinkCounters& counters() const override { return counters_; }
  std::string describe() const override;

  ReceiveStatus receive(Received& out, int timeout_ms);
  std::uint64_t error_frames_received() const { return error_frames_; }

 private:
  void open_socket();  // throws
  bool try_reopen();   // no throw; true when open again

  Options options_;
  int fd_ = -1;
  bool down_ = false;
  std::int64_t last_reopen_attempt_ns_ = 0;
  std::uint64_t error_frames_ = 0;
  LinkCounters counters_;
};

}  // namespace vimu::drivers::socketcan
