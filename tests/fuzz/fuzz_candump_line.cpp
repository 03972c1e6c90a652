// libFuzzer: arbitrary text as a candump -L line; a parsed line must format and re-parse
// to the same frame.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vimu/drivers/candump_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  vimu::drivers::candump::LogLine line;
  if (vimu::drivers::candump::parse_line(text, line) != vimu::drivers::candump::ParseError::None) return 0;
  if (line.remote || line.interface.empty() || line.interface.find('\0') != std::string::npos) return 0;
  const std::string again = vimu::drivers::candump::format_line(line.timestamp_ns, line.interface, line.frame);
  vimu::drivers::candump::LogLine reparsed;
  if (vimu::drivers::candump::parse_line(again, reparsed) != vimu::drivers::candump::ParseError::None) __builtin_trap();
  if (reparsed.frame.id != line.frame.id || reparsed.frame.length != line.frame.length || reparsed.frame.data != line.frame.data ||
      reparsed.frame.format != line.frame.format) {
    __builtin_trap();
  }
  return 0;
}
