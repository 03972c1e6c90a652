#include "vimu/drivers/serial/serial_link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace vimu::drivers::serial {
namespace {

// Closes a descriptor unless released: set-up steps that throw must not leak it.
struct FdGuard {
  explicit FdGuard(int descriptor) : fd(descriptor) {}
  int fd = -1;
  FdGuard(const FdGuard&) = delete;
  FdGuard& operator=(const FdGuard&) = delete;
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
  int release() {
    const int out = fd;
    fd = -1;
    return out;
  }
};

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " " + path + ": " + std::strerror(errno));
}

// Raw 8N1. `blocking_reads`: a read waits for at least one byte (VMIN 1); otherwise it
// returns at once (VMIN 0), which stdio readers would take for the end of the file.
void make_raw(int fd, const std::string& path, unsigned speed, bool blocking_reads) {
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) fail("cannot read the terminal settings of", path);
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = blocking_reads ? 1 : 0;
  tio.c_cc[VTIME] = 0;
  if (speed != 0 && (cfsetispeed(&tio, speed) != 0 || cfsetospeed(&tio, speed) != 0)) fail("cannot set the baud rate of", path);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) fail("cannot set raw mode on", path);
}

// Points `link` at `target` atomically (a new link renamed over the old one), replacing only
// a symbolic link: a file or directory of the user's there is refused, not removed.
void make_symlink(const std::string& link, const std::string& target) {
  struct stat info {};
  if (::lstat(link.c_str(), &info) == 0 && !S_ISLNK(info.st_mode)) {
    throw std::runtime_error("cannot name the pty " + link + ": it exists and is not a symbolic link");
  }
  const std::string temporary = link + ".vimu-" + std::to_string(::getpid());
  ::unlink(temporary.c_str());
  if (::symlink(target.c_str(), temporary.c_str()) != 0) fail("cannot create the pty's link", link);
  if (::rename(temporary.c_str(), link.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    errno = saved;
    fail("cannot create the pty's link", link);
  }
}

// Removes `link` if it still points at `target` (another emulator may have taken the name since).
void remove_symlink(const std::string& link, const std::string& target) {
  std::array<char, 4096> buffer{};
  const ssize_t length = ::readlink(link.c_str(), buffer.data(), buffer.size() - 1);
  if (length > 0 && std::string(buffer.data(), static_cast<std::size_t>(length)) == target) ::unlink(link.c_str());
}

}  // namespace

unsigned speed_constant(std::uint32_t baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    case 4000000:
      return B4000000;
    default:
      return 0;
  }
}

SerialLink::SerialLink(int fd, std::string path, std::string slave_path, std::uint32_t baud)
    : fd_(fd), path_(std::move(path)), slave_path_(std::move(slave_path)), baud_(baud) {}

SerialLink::SerialLink(SerialLink&& other) noexcept
    : fd_(other.fd_),
      path_(std::move(other.path_)),
      slave_path_(std::move(other.slave_path_)),
      link_path_(std::move(other.link_path_)),
      baud_(other.baud_),
      lost_reader_(other.lost_reader_),
      buffer_(other.buffer_),
      head_(other.head_),
      size_(other.size_),
      counters_(other.counters_) {
  other.fd_ = -1;
  other.link_path_.clear();
}

SerialLink::~SerialLink() {
  // The name first: a receiver reopening it must not find it while the pty is going away.
  if (!link_path_.empty()) remove_symlink(link_path_, slave_path_);
  if (fd_ >= 0) ::close(fd_);
}

SerialLink SerialLink::open_tty(const std::string& path, std::uint32_t baud) {
  const unsigned speed = baud == 0 ? 0 : speed_constant(baud);  // 0: leave the line's speed as it is
  if (baud != 0 && speed == 0) throw std::runtime_error("unsupported baud rate " + std::to_string(baud) + " for " + path);
  FdGuard fd{::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC)};
  if (fd.fd < 0) fail("cannot open", path);
  if (!isatty(fd.fd)) {
    errno = ENOTTY;
    fail("not a serial port:", path);
  }
  make_raw(fd.fd, path, speed, false);
  return SerialLink(fd.release(), path, "", baud);
}

SerialLink SerialLink::open_pty(const std::string& link_path) {
  FdGuard fd{posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC)};
  if (fd.fd < 0) fail("cannot create a pseudo-terminal", "(posix_openpt)");
  if (grantpt(fd.fd) != 0 || unlockpt(fd.fd) != 0) fail("cannot unlock a pseudo-terminal", "(grantpt/unlockpt)");
  char name[128];
  if (ptsname_r(fd.fd, name, sizeof name) != 0) fail("cannot name a pseudo-terminal", "(ptsname)");
  make_raw(fd.fd, name, 0, true);  // the master's settings are the slave's: its reader blocks for data
  // A master reports hang-up only once its slave has been opened and closed: do that once,
  // so that peer_connected() is false until a reader opens the slave.
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave >= 0) ::close(slave);
  if (!link_path.empty()) make_symlink(link_path, name);
  SerialLink made(fd.release(), "pty", name, 0);
  made.link_path_ = link_path;
  return made;
}

std::string SerialLink::describe() const {
  if (slave_path_.empty()) return "serial " + path_ + " at " + std::to_string(baud_) + " baud";
  return link_path_.empty() ? "pty " + slave_path_ : "pty " + link_path_ + " -> " + slave_path_;
}

bool SerialLink::reader_gone(const pollfd& polled) {
  if (slave_path_.empty() || (polled.revents & POLLHUP) == 0) return false;
  lost_reader_ = counters_.bytes_sent > 0;  // a reader that read before has gone
  return true;
}

bool SerialLink::peer_connected() const {
  pollfd p{fd_, POLLOUT, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  return (p.revents & POLLHUP) == 0;
}

void SerialLink::write_some() {
  while (size_ > 0) {
    const std::size_t contiguous = std::min(size_, kWriteBufferBytes - head_);
    const ssize_t written = ::write(fd_, buffer_.data() + head_, contiguous);
    if (written <= 0) {
      if (written < 0 && errno == EINTR) continue;
      return;  // EAGAIN (full), EIO (no reader on a pty yet): keep it buffered
    }
    const auto n = static_cast<std::size_t>(written);
    // A reader has the pty again only when the hang-up has gone: a pty takes writes with no
    // reader too, whenever its buffer has room (the kernel makes room at its own pace, which
    // under load counted a reader that never came).
    if (lost_reader_ && peer_connected()) {
      lost_reader_ = false;
      ++counters_.reopened;
    }
    counters_.bytes_sent += n;
    head_ = (head_ + n) % kWriteBufferBytes;
    size_ -= n;
  }
}

SendResult SerialLink::send(const protocol::CanFrame& frame, std::int64_t, std::int64_t deadline_ns) {
  std::array<std::uint8_t, protocol::serial::kMaxWireBytes> packet{};
  const std::size_t length = protocol::serial::encode_packet(frame, packet.data(), packet.size());
  if (length == 0) {
    ++counters_.frames_dropped;  // not an encodable frame
    return SendResult::Dropped;
  }
  write_some();
  while (kWriteBufferBytes - size_ < length) {
    const std::int64_t left_ns = deadline_ns - monotonic_ns();
    if (left_ns <= 0) {
      ++counters_.frames_dropped;
      return SendResult::Dropped;
    }
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(std::min<std::int64_t>(left_ns / 1000000 + 1, 1000)));
    if (reader_gone(p)) {
      // A pty with no reader: poll returns at once, so waiting would spin until the deadline
      // (5 s per frame in --fast). The frame is lost, counted as a send on a down link.
      ++counters_.interface_down;
      ++counters_.frames_dropped;
      return SendResult::Dropped;
    }
    ++counters_.busy_retries;
    write_some();
  }
  for (std::size_t i = 0; i < length; ++i) buffer_[(head_ + size_ + i) % kWriteBufferBytes] = packet[i];
  size_ += length;
  ++counters_.frames_sent;
  write_some();
  return SendResult::Sent;
}

bool SerialLink::flush(std::int64_t deadline_ns) {
  write_some();
  while (size_ > 0) {
    const std::int64_t left_ns = deadline_ns - monotonic_ns();
    if (left_ns <= 0) return false;
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(std::min<std::int64_t>(left_ns / 1000000 + 1, 100)));
    if (reader_gone(p)) return false;  // nobody will read it
    write_some();
  }
  if (slave_path_.empty()) {
    tcdrain(fd_);
    return true;
  }
  // pty: the kernel discards what the reader has not read yet when the master closes, so
  // wait until the slave's input queue is empty (the master cannot see it; a second,
  // non-reading descriptor on the slave can) and stays empty for kPtyQuietNs: data still
  // in the tty layer's intermediate buffer is not counted until it moves on.
  constexpr std::int64_t kPtyQuietNs = 50'000'000;
  // No reader now: nothing will drain what is queued, so answer at once. Whether the last
  // reader read it all cannot be told (opening the slave again may discard its queue), so
  // anything sent counts as not drained: a warning too many rather than a silent loss.
  if (!peer_connected()) return counters_.bytes_sent == 0;
  const int probe = ::open(slave_path_.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (probe < 0) return true;
  bool drained = false;
  std::int64_t empty_since = -1;
  for (;;) {
    int unread = 0;
    const std::int64_t now = monotonic_ns();
    if (::ioctl(probe, FIONREAD, &unread) != 0) {
      drained = true;
      break;
    }
    if (unread > 0) {
      empty_since = -1;
    } else if (empty_since < 0) {
      empty_since = now;
    } else if (now - empty_since >= kPtyQuietNs) {
      drained = true;
      break;
    }
    if (now >= deadline_ns) break;
    usleep(1000);
  }
  ::close(probe);
  return drained;
}

SerialReader::SerialReader(const std::string& path, std::uint32_t baud) : path_(path) {
  // Guarded until set up: a constructor that throws runs no destructor, and the host retries
  // opening in a loop (no descriptor leaks from a failed attempt).
  FdGuard fd{::open(path.c_str(), O_RDONLY | O_NOCTTY | O_CLOEXEC)};
  if (fd.fd < 0) fail("cannot open", path);
  if (isatty(fd.fd)) {
    const unsigned speed = baud == 0 ? 0 : speed_constant(baud);
    if (baud != 0 && speed == 0) throw std::runtime_error("unsupported baud rate " + std::to_string(baud));
    make_raw(fd.fd, path, speed, true);
  }
  fd_ = fd.release();
}

SerialReader::~SerialReader() {
  if (fd_ >= 0) ::close(fd_);
}

long SerialReader::read(std::uint8_t* out, std::size_t capacity, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready == 0) return 0;
  if (ready < 0) return errno == EINTR ? 0 : -1;
  const ssize_t n = ::read(fd_, out, capacity);
  if (n > 0) return static_cast<long>(n);
  if (n == 0 || errno == EIO) return -1;  // hang-up
  return errno == EAGAIN || errno == EINTR ? 0 : -1;
}

}  // namespace vimu::drivers::serial
