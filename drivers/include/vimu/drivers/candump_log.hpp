#pragma once
// The can-utils log line format (`candump -L`, `candump -l`, read by `canplayer`):
//   (1700000000.123456) vcan0 123#DEADBEEF        classic, 3 hex digits = standard id
//   (1700000000.123456) vcan0 12345678#DEADBEEF   8 hex digits = extended id
//   (1700000000.123456) vcan0 123##1DEADBEEF...   CAN FD: flags nibble, then data
//   (1700000000.123456) vcan0 123#R               remote request (no data)
//   (1700000000.123456) vcan0 20000080#00...      error frame (candump -e: CAN_ERR_FLAG in the id)
// The bare cansend form `123#DEADBEEF` (no time, no interface) is accepted too.
#include <cstdint>
#include <string>
#include <string_view>

#include "vimu/protocol/can_frame.hpp"

namespace vimu::drivers::candump {

struct LogLine {
  bool has_timestamp = false;
  std::int64_t timestamp_ns = 0;  // reception time, nanoseconds since the epoch
  std::string interface;          // empty for the bare form
  bool remote = false;            // RTR frame: no data
  bool error_frame = false;       // a controller error report; frame.id is the error class mask
  protocol::CanFrame frame;
};

// The longest line candump -L writes is ~180 bytes (CAN FD, 64 bytes, 15-character interface);
// longer lines are refused before they are parsed (an endless line must not fill memory).
inline constexpr std::size_t kMaxLineBytes = 512;
// Linux names interfaces in 15 bytes (IFNAMSIZ); other loggers write channel names such as
// "PCAN_USBBUS1". A longer name is refused, so every accepted line formats back within the limit.
inline constexpr std::size_t kMaxInterfaceBytes = 64;
// "(" 10 digits "." 6 digits ") " name " " 8-digit id "##" flags, 64 data bytes as hex.
static_assert(1 + 10 + 1 + 6 + 2 + kMaxInterfaceBytes + 1 + 8 + 2 + 1 + 2 * 64 <= kMaxLineBytes);

enum class ParseError : std::uint8_t {
  None,
  Empty,  // blank line or comment (callers usually skip these)
  BadTimestamp,
  MissingFrame,
  BadId,
  MissingSeparator,
  BadFdFlags,
  BadData,      // non-hex or odd number of hex digits
  TooLong,      // more data than the frame format allows
  BadFdLength,  // not one of the CAN FD lengths
  TrailingGarbage,
  LineTooLong,    // over kMaxLineBytes
  NulByte,        // binary data in a text log
  LongInterface,  // interface name over kMaxInterfaceBytes
};

// Exactly one verdict per line of a log; what every reader of candump logs counts and reports.
struct LineCounts {
  std::uint64_t data_frames = 0;     // classic and FD data frames (handed on)
  std::uint64_t fd_frames = 0;       // ... of which CAN FD
  std::uint64_t fd_error_state = 0;  // ... FD frames with the ESI flag (sender error-passive)
  std::uint64_t remote_frames = 0;   // RTR: no data, not handed on
  std::uint64_t error_frames = 0;    // controller error reports, not handed on
  std::uint64_t blank_lines = 0;     // blank lines and '#' comments
  std::uint64_t torn_lines = 0;      // a last line without newline: skipped
  std::uint64_t malformed_lines = 0;
  std::uint64_t lines() const { return data_frames + remote_frames + error_frames + blank_lines + torn_lines + malformed_lines; }
};
// Counts the verdict of one line; true when the line carries a data frame to hand on.
bool count_line(ParseError error, const LogLine& line, LineCounts& counts);

const char* describe(ParseError error);
// A line as it may be shown in a message: bytes outside printable ASCII as \xNN (a binary
// file's bytes never reach the terminal raw), at most `most` bytes of it, "..." after a cut.
std::string printable_excerpt(std::string_view line, std::size_t most = 80);

ParseError parse_line(std::string_view line, LogLine& out);

// One log line without trailing newline, as candump -L writes it.
std::string format_line(std::int64_t timestamp_ns, std::string_view interface, const protocol::CanFrame& frame);

}  // namespace vimu::drivers::candump
