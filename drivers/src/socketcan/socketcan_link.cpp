#include "vimu/drivers/socketcan/socketcan_link.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/errqueue.h>
#include <linux/net_tstamp.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace vimu::drivers::socketcan {
namespace {

bool is_down_error(int error) { return error == ENETDOWN || error == ENXIO || error == ENODEV; }

std::int64_t to_ns(const timespec& t) { return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec; }

}  // namespace

const char* timestamp_source_name(TimestampSource source) {
  switch (source) {
    case TimestampSource::None:
      return "none";
    case TimestampSource::Software:
      return "kernel software";
    case TimestampSource::Hardware:
      return "hardware";
    case TimestampSource::Legacy:
      return "SO_TIMESTAMP";
  }
  return "?";
}

SocketCanLink::SocketCanLink(Options options) : options_(std::move(options)) { open_socket(); }

SocketCanLink::~SocketCanLink() {
  if (fd_ >= 0) ::close(fd_);
}

std::string SocketCanLink::describe() const { return (options_.fd ? "CAN FD " : "CAN ") + options_.interface; }

void SocketCanLink::open_socket() {
  const std::string& name = options_.interface;
  if (name.empty() || name.size() >= IFNAMSIZ) throw std::runtime_error("bad CAN interface name '" + name + "'");
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int error = errno;
    if (error == EAFNOSUPPORT || error == EPROTONOSUPPORT) {
      throw std::runtime_error("cannot open a CAN socket: this kernel has no SocketCAN (" + std::string(std::strerror(error)) +
                               "); see tests/realkernel for running under a kernel that has it");
    }
    throw std::runtime_error("cannot open a CAN socket: " + std::string(std::strerror(error)));
  }
  auto fail = [&](const std::string& what) {
    const int error = errno;
    ::close(fd);
    throw std::runtime_error(what + " " + name + ": " + std::strerror(error));
  };
  ifreq request{};
  std::memcpy(request.ifr_name, name.c_str(), name.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &request) < 0) fail("no CAN interface");
  const int index = request.ifr_ifindex;
  if (options_.fd) {
    if (::ioctl(fd, SIOCGIFMTU, &request) < 0) fail("cannot read the MTU of");
    if (request.ifr_mtu < static_cast<int>(CANFD_MTU)) {
      ::close(fd);
      throw std::runtime_error("interface " + name + " has MTU " + std::to_string(request.ifr_mtu) + ": CAN FD needs 72 (ip link set " +
                               name + " mtu 72)");
    }
    const int enable = 1;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &enable, sizeof enable) < 0) fail("cannot enable CAN FD on");
  }
  if (options_.node_mask != 0) {
    std::vector<can_filter> filters;
    for (unsigned node = 0; node < 16; ++node) {
      if ((static_cast<unsigned>(options_.node_mask) >> node) & 1U) {
        filters.push_back({static_cast<canid_t>(options_.bus_base + 16 * node), static_cast<canid_t>(CAN_EFF_FLAG | CAN_RTR_FLAG | 0x7F0)});
      }
    }
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(), static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
      fail("cannot set receive filters on");
    }
  }
  if (options_.error_frames) {
    const can_err_mask_t mask = CAN_ERR_MASK;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) fail("cannot receive error frames on");
  }
  if (options_.receive_buffer_bytes > 0 &&
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &options_.receive_buffer_bytes, sizeof options_.receive_buffer_bytes) < 0) {
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &options_.receive_buffer_bytes, sizeof options_.receive_buffer_bytes);  // capped
  }
  const int loopback = options_.loopback ? 1 : 0;
  ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loopback, sizeof loopback);
  // Kernel receive timestamps: SO_TIMESTAMPING (software and hardware), else SO_TIMESTAMP.
  const int stamping =
      SOF_TIMESTAMPING_RX_SOFTWARE | SOF_TIMESTAMPING_SOFTWARE | SOF_TIMESTAMPING_RX_HARDWARE | SOF_TIMESTAMPING_RAW_HARDWARE;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPING, &stamping, sizeof stamping) < 0) {
    const int enable = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &enable, sizeof enable);
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = index;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) < 0) fail("cannot bind to");
  fd_ = fd;
  down_ = false;
}

bool SocketCanLink::try_reopen() {
  const std::int64_t now = monotonic_ns();
  if (now - last_reopen_attempt_ns_ < kReopenIntervalNs) return false;
  last_reopen_attempt_ns_ = now;
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  try {
    open_socket();
  } catch (const std::exception&) {
    return false;
  }
  // Bound again: the interface exists; it may still be administratively down.
  ifreq request{};
  std::memcpy(request.ifr_name, options_.interface.c_str(), options_.interface.size() + 1);
  if (::ioctl(fd_, SIOCGIFFLAGS, &request) < 0 || (request.ifr_flags & IFF_UP) == 0) {
    down_ = true;
    return false;
  }
  ++counters_.reopened;
  return true;
}

SendResult SocketCanLink::send(const protocol::CanFrame& frame, std::int64_t, std::int64_t deadline_ns) {
  if (down_ && !try_reopen()) {
    ++counters_.interface_down;
    ++counters_.frames_dropped;
    return SendResult::Dropped;
  }
  canfd_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U);
  raw.len = frame.length;
  std::memcpy(raw.data, frame.data.data(), frame.length);
  std::size_t size = CAN_MTU;
  if (frame.format == protocol::FrameFormat::Fd) {
    if (!options_.fd) {
      ++counters_.frames_dropped;
      return SendResult::Dropped;  // an FD frame on a classic link is a configuration error upstream
    }
    raw.flags = static_cast<__u8>(frame.fd_flags | CANFD_FDF);
    size = CANFD_MTU;
  }
  bool waited = false;
  for (;;) {
    const ssize_t written = options_.write_function != nullptr ? options_.write_function(fd_, &raw, size) : ::write(fd_, &raw, size);
    if (written == static_cast<ssize_t>(size)) {
      ++counters_.frames_sent;
      counters_.bytes_sent += frame.length;
      return SendResult::Sent;
    }
    const int error = errno;
    if (written < 0 && error == EINTR) continue;
    if (written < 0 && is_down_error(error)) {
      down_ = true;
      ++counters_.interface_down;
      ++counters_.frames_dropped;
      return SendResult::Dropped;
    }
    if (written < 0 && (error == ENOBUFS || error == EAGAIN)) {
      // The transmit queue is full: wait for room in short polls, never past the deadline.
      const std::int64_t left_ns = deadline_ns - monotonic_ns();
      if (!waited) ++counters_.busy_retries;
      waited = true;
      if (left_ns <= 0) {
        ++counters_.frames_dropped;
        return SendResult::Dropped;
      }
      pollfd p{fd_, POLLOUT, 0};
      const timespec wait{0, std::min<std::int64_t>(left_ns, 200'000)};
      ::ppoll(&p, 1, &wait, nullptr);
      continue;
    }
    ++counters_.frames_dropped;
    return SendResult::Dropped;
  }
}

ReceiveStatus SocketCanLink::receive(Received& out, int timeout_ms) {
  if (down_ && !try_reopen()) return ReceiveStatus::InterfaceDown;
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready <= 0) return ReceiveStatus::Timeout;
  canfd_frame raw{};
  iovec io{&raw, sizeof raw};
  std::array<char, CMSG_SPACE(sizeof(timespec) * 3) + CMSG_SPACE(sizeof(timeval))> control{};
  msghdr message{};
  message.msg_iov = &io;
  message.msg_iovlen = 1;
  message.msg_control = control.data();
  message.msg_controllen = control.size();
  const ssize_t n = ::recvmsg(fd_, &message, 0);
  if (n < 0) {
    if (is_down_error(errno)) {
      down_ = true;
      return ReceiveStatus::InterfaceDown;
    }
    return ReceiveStatus::Timeout;
  }
  out = Received{};
  out.frame.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
  out.frame.id = raw.can_id & (out.frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.frame.length = std::min<std::uint8_t>(raw.len, n == static_cast<ssize_t>(CANFD_MTU) ? 64 : 8);
  std::memcpy(out.frame.data.data(), raw.data, out.frame.length);
  if (n == static_cast<ssize_t>(CANFD_MTU)) {
    out.frame.format = protocol::FrameFormat::Fd;
    out.frame.fd_flags = static_cast<std::uint8_t>(raw.flags & (CANFD_BRS | CANFD_ESI));
  }
  if ((raw.can_id & CAN_ERR_FLAG) != 0) {
    out.error_frame = true;
    out.error_class = raw.can_id & CAN_ERR_MASK;
    ++error_frames_;
  }
  for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPING) {
      timespec stamps[3];
      std::memcpy(stamps, CMSG_DATA(c), sizeof stamps);
      if (stamps[2].tv_sec != 0 || stamps[2].tv_nsec != 0) {
        out.timestamp_ns = to_ns(stamps[2]);
        out.source = TimestampSource::Hardware;
      } else {
        out.timestamp_ns = to_ns(stamps[0]);
        out.source = TimestampSource::Software;
      }
    } else if (c->cmsg_type == SO_TIMESTAMP) {
      timeval stamp{};
      std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
      out.timestamp_ns = static_cast<std::int64_t>(stamp.tv_sec) * 1000000000 + stamp.tv_usec * 1000;
      out.source = TimestampSource::Legacy;
    }
  }
  return ReceiveStatus::Frame;
}

}  // namespace vimu::drivers::socketcan
