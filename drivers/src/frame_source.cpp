#include "vimu/drivers/frame_source.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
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

class CandumpSource final : public FrameSource {
 public:
  explicit CandumpSource(const std::string& path) : path_(path) {
    if (path == "-") return;
    if (std::filesystem::is_directory(path)) throw std::runtime_error(path + " is a directory, not a candump log");
    file_.open(path);
    if (!file_) throw std::runtime_error("cannot open " + path);
    in_ = &file_;
  }
  bool poll(int, const Sink& sink) override {
    std::string line;
    for (int i = 0; i < 4096; ++i) {
      if (!std::getline(*in_, line)) {
        if (in_->bad()) throw std::runtime_error("cannot read " + path_);
        return false;
      }
      ++line_number_;
      candump::LogLine parsed;
      const auto error = candump::parse_line(line, parsed);
      if (error == candump::ParseError::Empty) continue;
      if (error != candump::ParseError::None) {
        if (in_->eof()) {
          ++counters_.torn_lines;  // a torn last line (the writer was killed): skipped, reported
          return false;
        }
        throw std::runtime_error(path_ + ":" + std::to_string(line_number_) + ": " + candump::describe(error));
      }
      if (interface_.empty()) interface_ = parsed.interface;
      if (parsed.remote) continue;
      sink(parsed.frame, parsed.has_timestamp ? parsed.timestamp_ns : realtime_ns());
    }
    return true;
  }
  std::string interface_name() const override { return interface_.empty() ? "vcan0" : interface_; }

 private:
  std::string path_;
  std::ifstream file_;
  std::istream* in_ = &std::cin;
  std::uint64_t line_number_ = 0;
  std::string interface_;
};

}  // namespace

std::unique_ptr<FrameSource> open_frame_source(const LinkSpec& spec, const SourceOptions& options) {
  switch (spec.kind) {
    case LinkKind::Can:
    case LinkKind::CanFd: return std::make_unique<CanSource>(spec.target, spec.kind == LinkKind::CanFd);
    case LinkKind::Candump:
    case LinkKind::CandumpFd: return std::make_unique<CandumpSource>(spec.target);
    case LinkKind::Serial: return std::make_unique<SerialSource>(spec.target, spec.baud, options.exit_on_hangup);
    case LinkKind::Pty: break;
  }
  throw std::runtime_error("a pty link is made by the sender (vimu emulate --link pty prints its path); "
                           "receive with --link serial:PATH");
}

}  // namespace vimu::drivers
