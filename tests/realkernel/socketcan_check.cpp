// SocketCAN driver checks that need a kernel with CAN (run inside the real-kernel harness,
// see run.sh): receive filters by node, kernel timestamps, error frames, FD refusal on a small MTU,
// interface down and up, and the ENOBUFS retry path (vcan has no transmit queue, so the
// error is injected through Options::write_function). Prints ok/FAIL lines and a count.
// Usage: socketcan_check IFACE SMALL_MTU_IFACE
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include "vimu/drivers/socketcan/socketcan_link.hpp"

using namespace vimu;
using drivers::socketcan::Options;
using drivers::socketcan::SocketCanLink;

namespace {

int failures = 0;
void check(bool condition, const std::string& what) {
  std::printf("%s %s\n", condition ? "ok  " : "FAIL", what.c_str());
  if (!condition) ++failures;
}

protocol::CanFrame frame(std::uint32_t id, std::uint8_t fill) {
  protocol::CanFrame f;
  f.id = id;
  f.length = 8;
  for (auto& b : f.data) b = fill;
  return f;
}

int busy_left = 0;
ssize_t busy_then_write(int fd, const void* data, std::size_t size) {
  if (busy_left > 0) {
    --busy_left;
    errno = ENOBUFS;
    return -1;
  }
  return ::write(fd, data, size);
}
ssize_t always_busy(int, const void*, std::size_t) {
  errno = ENOBUFS;
  return -1;
}

// Filters: node 0, node 2 and a foreign id are sent; only node 2's frame arrives.
void check_filters(const std::string& iface, SocketCanLink& sender) {
  Options receive_options;
  receive_options.interface = iface;
  receive_options.node_mask = 1U << 2;  // node 2 only
  SocketCanLink receiver(receive_options);
  const std::int64_t soon = drivers::monotonic_ns() + 100'000'000;
  sender.send(frame(0x100, 1), 0, soon);
  sender.send(frame(0x123, 2), 0, soon);
  sender.send(frame(0x7FF, 3), 0, soon);
  drivers::socketcan::Received got;
  int received = 0;
  std::uint32_t last_id = 0;
  while (receiver.receive(got, 200) == drivers::socketcan::ReceiveStatus::Frame) {
    ++received;
    last_id = got.frame.id;
    check(
        got.source != drivers::socketcan::TimestampSource::None && std::llabs(got.timestamp_ns - drivers::realtime_ns()) < 5'000'000'000LL,
        std::string("kernel receive timestamp (") + drivers::socketcan::timestamp_source_name(got.source) + ")");
  }
  check(received == 1 && last_id == 0x123, "node filter passes node 2 only (" + std::to_string(received) + " frames)");
}

// Error frames: vcan makes none, so one is written with a plain raw socket.
void check_error_frames(const std::string& iface) {
  Options error_options;
  error_options.interface = iface;
  SocketCanLink error_receiver(error_options);  // error frames on by default
  const int raw = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(if_nametoindex(iface.c_str()));
  ::bind(raw, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  can_frame error{};
  error.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  error.len = CAN_ERR_DLC;
  const bool written = ::write(raw, &error, sizeof error) == static_cast<ssize_t>(sizeof error);
  ::close(raw);
  drivers::socketcan::Received frame;
  const bool got_one = error_receiver.receive(frame, 500) == drivers::socketcan::ReceiveStatus::Frame;
  check(written && got_one && frame.error_frame && (frame.error_class & CAN_ERR_BUSOFF) != 0 && error_receiver.error_frames_received() == 1,
        "an error frame (bus-off) is received as one, with its class");
}

// CAN FD on an interface with the classic MTU: a clear refusal.
void check_refusals(const std::string& small) {
  try {
    Options fd_options;
    fd_options.interface = small;
    fd_options.fd = true;
    SocketCanLink refused(fd_options);
    check(false, "CAN FD on MTU 16 refused");
  } catch (const std::exception& error) {
    check(std::string(error.what()).find("mtu 72") != std::string::npos, std::string("CAN FD on MTU 16: ") + error.what());
  }
  try {
    Options missing;
    missing.interface = "vcan9";
    SocketCanLink absent(missing);
    check(false, "missing interface refused");
  } catch (const std::exception& error) {
    check(std::string(error.what()).find("vcan9") != std::string::npos, std::string("missing interface: ") + error.what());
  }
}

// Interface down: sends are dropped and counted; after up, the link reopens by itself.
void check_down_up(const std::string& iface, SocketCanLink& sender) {
  check(std::system(("ip link set " + iface + " down").c_str()) == 0, "ip link set down");
  const auto down_result = sender.send(frame(0x100, 4), 0, drivers::monotonic_ns() + 10'000'000);
  check(down_result == drivers::SendResult::Dropped && sender.counters().interface_down >= 1,
        "send on a down interface: dropped and counted");
  check(std::system(("ip link set " + iface + " up").c_str()) == 0, "ip link set up");
  usleep(static_cast<useconds_t>(drivers::socketcan::kReopenIntervalNs / 1000 + 20000));
  const auto up_result = sender.send(frame(0x100, 5), 0, drivers::monotonic_ns() + 10'000'000);
  check(up_result == drivers::SendResult::Sent && sender.counters().reopened == 1,
        "after up: sent, reopened " + std::to_string(sender.counters().reopened));
}

// ENOBUFS: retried within the deadline, then sent; or dropped at the deadline.
void check_busy(const std::string& iface) {
  Options busy_options;
  busy_options.interface = iface;
  busy_options.write_function = busy_then_write;
  SocketCanLink busy(busy_options);
  busy_left = 3;
  check(busy.send(frame(0x100, 6), 0, drivers::monotonic_ns() + 100'000'000) == drivers::SendResult::Sent &&
            busy.counters().busy_retries == 1 && busy.counters().frames_sent == 1,
        "ENOBUFS three times, then room: sent, one busy episode counted");
  busy_options.write_function = always_busy;
  SocketCanLink full(busy_options);
  const std::int64_t start = drivers::monotonic_ns();
  const auto full_result = full.send(frame(0x100, 7), 0, start + 2'000'000);
  const std::int64_t waited = drivers::monotonic_ns() - start;
  check(full_result == drivers::SendResult::Dropped && full.counters().frames_dropped == 1,
        "ENOBUFS until the deadline: dropped and counted after " + std::to_string(waited / 1000) + " us (budget 2000 us)");
  check(waited < 1'000'000'000, "the tick loop is not blocked past its budget (less than 1 s)");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string iface = argc > 1 ? argv[1] : "vcan0";
  const std::string small = argc > 2 ? argv[2] : "vcan1";
  Options send_options;
  send_options.interface = iface;
  SocketCanLink sender(send_options);
  check_filters(iface, sender);
  check_error_frames(iface);
  check_refusals(small);
  check_down_up(iface, sender);
  check_busy(iface);
  std::printf("socketcan_check: %d failed\n", failures);
  return failures == 0 ? 0 : 1;
}
