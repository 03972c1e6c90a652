#pragma once
// The can-utils log line format (`candump -L`, `candump -l`, read by `canplayer`):
//   (1700000000.123456) vcan0 123#DEADBEEF        classic, 3 hex digits = standard id
//   (1700000000.123456) vcan0 12345678#DEADBEEF   8 hex digits = extended id
//   (1700000000.123456) vcan0 123##1DEADBEEF...   CAN FD: flags nibble, then data
//   (1700000000.123456) vcan0 123#R               remote request (no data)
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
  protocol::CanFrame frame;
};

enum class ParseError : std::uint8_t {
  None,
  Empty,           // blank line or comment (callers usually skip these)
  BadTimestamp,
  MissingFrame,
  BadId,
  MissingSeparator,
  BadFdFlags,
  BadData,         // non-hex or odd number of hex digits
  TooLong,         // more data than the frame format allows
  BadFdLength,     // not one of the CAN FD lengths
  TrailingGarbage,
};

const char* describe(ParseError error);

ParseError parse_line(std::string_view line, LogLine& out);

// One log line without trailing newline, as candump -L writes it.
std::string format_line(std::int64_t timestamp_ns, std::string_view interface, const protocol::CanFrame& frame);

}  // namespace vimu::drivers::candump
