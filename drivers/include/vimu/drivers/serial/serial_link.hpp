#pragma once
// Serial links carrying COBS packets (protocol/serial.hpp): a tty in raw mode at a given
// baud, or a pseudo-terminal whose slave path a local receiver opens (no hardware, no root).
// Writes are non-blocking through a bounded buffer: a packet that does not fit by its
// deadline is dropped and counted. The reader side resynchronizes on COBS delimiters.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

struct pollfd;

#include "vimu/drivers/frame_link.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::drivers::serial {

inline constexpr std::size_t kWriteBufferBytes = 64 * 1024;

// The termios speed constant for a baud rate, or 0 if the kernel has none.
unsigned speed_constant(std::uint32_t baud);

class SerialLink final : public FrameLink {
 public:
  // A tty (e.g. /dev/ttyUSB0) in raw 8N1 mode at `baud` (0: its speed left as it is); throws naming the device.
  static SerialLink open_tty(const std::string& path, std::uint32_t baud);
  // A new pseudo-terminal; reader_path() is what the receiver opens. With `link_path`, a
  // symbolic link there names the slave until the link closes (as socat's PTY,link=): pty
  // numbers are reused, so a receiver that reopens a bare /dev/pts/N after this emulator is
  // gone can open another program's pty; the name goes away with the emulator instead. A
  // stale symbolic link (an emulator killed by SIGKILL) is replaced; anything else there is
  // refused.
  static SerialLink open_pty(const std::string& link_path = "");

  SerialLink(SerialLink&& other) noexcept;
  SerialLink& operator=(SerialLink&&) = delete;
  SerialLink(const SerialLink&) = delete;
  ~SerialLink() override;

  SendResult send(const protocol::CanFrame& frame, std::int64_t timestamp_ns, std::int64_t deadline_ns) override;
  bool flush(std::int64_t deadline_ns) override;
  const LinkCounters& counters() const override { return counters_; }
  std::string describe() const override;

  const std::string& slave_path() const { return slave_path_; }
  // The path a receiver should open: the link when one was asked for, else the slave.
  const std::string& reader_path() const { return link_path_.empty() ? slave_path_ : link_path_; }
  // pty: whether a receiver has the slave open (the master reports hang-up until one does).
  bool peer_connected() const;
  // Bits per second the line carries (0 for a pty: no limit but the reader's pace).
  std::uint32_t baud() const { return baud_; }
  std::size_t buffered() const { return size_; }

 private:
  SerialLink(int fd, std::string path, std::string slave_path, std::uint32_t baud);
  void write_some();  // as much of the buffer as the fd takes now
  // pty: whether a poll of the master says no reader has the slave open (a tty: never).
  bool reader_gone(const struct pollfd& polled);

  int fd_ = -1;
  std::string path_;
  std::string slave_path_;
  std::string link_path_;  // pty: the symbolic link to slave_path_, removed on close
  std::uint32_t baud_ = 0;
  bool lost_reader_ = false;  // pty: its reader hung up after reading; the next write counts as reopened
  std::array<std::uint8_t, kWriteBufferBytes> buffer_{};
  std::size_t head_ = 0, size_ = 0;  // ring
  LinkCounters counters_;
};

// Reading side (for receivers and tests): raw mode, blocking reads with a timeout.
class SerialReader {
 public:
  explicit SerialReader(const std::string& path, std::uint32_t baud = 0);  // baud 0: leave as is (pty)
  ~SerialReader();
  SerialReader(const SerialReader&) = delete;
  SerialReader& operator=(const SerialReader&) = delete;
  // Bytes read into `out` (0 on timeout); -1 when the other side hung up.
  long read(std::uint8_t* out, std::size_t capacity, int timeout_ms);

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace vimu::drivers::serial
