#include "vimu/drivers/frame_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "vimu/drivers/candump_log.hpp"
#include "vimu/drivers/frame_link.hpp"
#include "vimu/drivers/serial/serial_link.hpp"
#include "vimu/drivers/socketcan/socketcan_link.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::drivers {
namespace {

class SerialSource final : public FrameSource {
 public:
  SerialSource(std::string path, std::uint32_t baud, bool exit_on_hangup)
      : path_(std::move(path)), baud_(baud), exit_on_hangup_(exit_on_hangup) {
    open();
  }
  bool poll(int timeout_ms, const Sink& sink) override {
    if (!reader_) {
      // Reconnect with backoff: 100 ms doubling to 2 s.
      if (monotonic_ns() < retry_at_ns_) {
        usleep(static_cast<useconds_t>(timeout_ms) * 1000);
        return true;
      }
      try {
        open();
        ++counters_.reconnects;
      } catch (const std::exception&) {
        backoff_ns_ = std::min<std::int64_t>(backoff_ns_ * 2, 2'000'000'000);
        retry_at_ns_ = monotonic_ns() + backoff_ns_;
        return true;
      }
    }
    std::uint8_t bytes[4096];
    const long n = reader_->read(bytes, sizeof bytes, timeout_ms);
    if (n < 0) {
      ++counters_.hangups;
      reader_.reset();
      decoder_.discard_pending();  // a packet torn by the hang-up must not swallow the next link's first
      if (exit_on_hangup_) return false;
      retry_at_ns_ = monotonic_ns() + backoff_ns_;
      return true;
    }
    const std::int64_t now = realtime_ns();
    protocol::CanFrame frame;
    for (long i = 0; i < n; ++i) {
      if (decoder_.push(bytes[i], frame)) sink(frame, now);
    }
    return true;
  }
  std::string interface_name() const override { return "serial"; }

 private:
  void open() {
    reader_ = std::make_unique<serial::SerialReader>(path_, baud_);
    backoff_ns_ = 100'000'000;
  }
  std::string path_;
  std::uint32_t baud_;
  bool exit_on_hangup_;
  std::unique_ptr<serial::SerialReader> reader_;
  protocol::serial::Decoder decoder_;
  std::int64_t backoff_ns_ = 100'000'000, retry_at_ns_ = 0;
};

class CanSource final : public FrameSource {
 public:
  CanSource(const std::string& interface, bool fd) : name_(interface) {
    socketcan::Options options;
    options.interface = interface;
    options.fd = fd;
    link_ = std::make_unique<socketcan::SocketCanLink>(options);
  }
  bool poll(int timeout_ms, const Sink& sink) override {
    socketcan::Received received;
    auto status = link_->receive(received, timeout_ms);
    while (status == socketcan::ReceiveStatus::Frame) {
      if (received.error_frame) {
        ++counters_.error_frames;
      } else {
        sink(received.frame, received.timestamp_ns != 0 ? received.timestamp_ns : realtime_ns());
      }
      status = link_->receive(received, 0);
    }
    if (status == socketcan::ReceiveStatus::InterfaceDown) {
      ++counters_.interface_down;
      usleep(static_cast<useconds_t>(timeout_ms) * 1000);
    }
    counters_.reconnects = link_->counters().reopened;
    return true;
  }
  std::string interface_name() const override { return name_; }

 private:
  std::string name_;
  std::unique_ptr<socketcan::SocketCanLink> link_;
};

// A candump -L log from a file or a pipe (- = stdin), read with poll() so that a live pipe
// (`candump -L vcan0 | vimu host --link candump:-`) that goes quiet still lets the caller run
// its cadences. Lines are split here; a last line without a newline is torn: skipped and
// counted, even if it parses (it may have lost bytes).
class CandumpSource final : public FrameSource {
 public:
  explicit CandumpSource(const std::string& path) : path_(path) {
    if (path == "-") {
      fd_ = STDIN_FILENO;
      return;
    }
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error("cannot open candump log " + path + ": " + std::strerror(errno));
    struct stat info {};
    if (::fstat(fd_, &info) != 0 || !(S_ISREG(info.st_mode) || S_ISFIFO(info.st_mode))) {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(path + (S_ISDIR(info.st_mode) ? " is a directory" : " is a device or socket") + ", not a candump log");
    }
  }
  ~CandumpSource() override {
    if (fd_ > STDIN_FILENO) ::close(fd_);
  }
  CandumpSource(const CandumpSource&) = delete;
  CandumpSource& operator=(const CandumpSource&) = delete;

  bool poll(int timeout_ms, const Sink& sink) override {
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready < 0 && errno != EINTR) throw std::runtime_error("cannot read " + path_ + ": " + std::strerror(errno));
    if (ready <= 0) return true;
    char bytes[65536];
    const ssize_t n = ::read(fd_, bytes, sizeof bytes);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) return true;
      throw std::runtime_error("cannot read " + path_ + ": " + std::strerror(errno));
    }
    if (n == 0) {  // end of the log: what is left has no newline
      if (!pending_.empty()) handle_line(pending_, true, sink);
      return false;
    }
    std::size_t start = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      if (bytes[i] != '\n') continue;
      pending_.append(bytes + start, i - start);
      handle_line(pending_, false, sink);
      pending_.clear();
      start = i + 1;
    }
    pending_.append(bytes + start, static_cast<std::size_t>(n) - start);
    if (pending_.size() > candump::kMaxLineBytes) {
      throw std::runtime_error(path_ + ":" + std::to_string(line_number_ + 1) + ": " + candump::describe(candump::ParseError::LineTooLong));
    }
    return true;
  }
  std::string interface_name() const override { return interface_.empty() ? "vcan0" : interface_; }

 private:
  void handle_line(const std::string& line, bool torn, const Sink& sink) {
    ++line_number_;
    if (torn) {
      ++counters_.torn_lines;  // no newline: the writer was cut off; even a line that parses may be short
      return;
    }
    candump::LogLine parsed;
    const auto error = candump::parse_line(line, parsed);
    const bool data = candump::count_line(error, parsed, lines_);
    counters_.error_frames = lines_.error_frames;
    counters_.remote_frames = lines_.remote_frames;
    if (error == candump::ParseError::Empty) return;
    if (error != candump::ParseError::None) {
      throw std::runtime_error(path_ + ":" + std::to_string(line_number_) + ": " + candump::describe(error));
    }
    if (interface_.empty()) interface_ = parsed.interface;
    if (!data) return;  // remote and error frames: counted
    sink(parsed.frame, parsed.has_timestamp ? parsed.timestamp_ns : realtime_ns());
  }
  std::string path_;
  int fd_ = -1;
  std::string pending_;
  std::uint64_t line_number_ = 0;
  std::string interface_;
  candump::LineCounts lines_;
};

}  // namespace

std::unique_ptr<FrameSource> open_frame_source(const LinkSpec& spec, const SourceOptions& options) {
  switch (spec.kind) {
    case LinkKind::Can:
    case LinkKind::CanFd:
      return std::make_unique<CanSource>(spec.target, spec.kind == LinkKind::CanFd);
    case LinkKind::Candump:
    case LinkKind::CandumpFd:
      return std::make_unique<CandumpSource>(spec.target);
    case LinkKind::Serial:
      return std::make_unique<SerialSource>(spec.target, spec.baud, options.exit_on_hangup);
    case LinkKind::Pty:
      break;
  }
  throw std::runtime_error(
      "a pty link is made by the sender (vimu emulate --link pty prints its path); "
      "receive with --link serial:PATH");
}

}  // namespace vimu::drivers
