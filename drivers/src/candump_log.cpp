#include "vimu/drivers/candump_log.hpp"

#include <cstdint>
#include <cstdio>

namespace vimu::drivers::candump {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view trim(std::string_view text) {
  while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
  return text;
}

std::string_view next_token(std::string_view& text) {
  text = trim(text);
  std::size_t end = 0;
  while (end < text.size() && !is_blank(text[end])) ++end;
  std::string_view token = text.substr(0, end);
  text.remove_prefix(end);
  return token;
}

// "(seconds.fraction)" with 1..9 fraction digits.
bool parse_timestamp(std::string_view token, std::int64_t& ns) {
  if (token.size() < 4 || token.front() != '(' || token.back() != ')') return false;
  token = token.substr(1, token.size() - 2);
  const std::size_t dot = token.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot > 10) return false;  // 10 digits keep ns in int64
  const std::string_view whole = token.substr(0, dot);
  const std::string_view fraction = token.substr(dot + 1);
  if (fraction.empty() || fraction.size() > 9) return false;
  std::int64_t seconds = 0;
  for (char c : whole) {
    if (c < '0' || c > '9') return false;
    seconds = seconds * 10 + (c - '0');
  }
  // Nanoseconds since the epoch must fit int64 (until the year 2262).
  constexpr std::int64_t kMaxSeconds = INT64_MAX / 1000000000 - 1;
  if (seconds > kMaxSeconds) return false;
  std::int64_t fraction_ns = 0;
  for (char c : fraction) {
    if (c < '0' || c > '9') return false;
    fraction_ns = fraction_ns * 10 + (c - '0');
  }
  for (std::size_t i = fraction.size(); i < 9; ++i) fraction_ns *= 10;
  ns = seconds * 1000000000 + fraction_ns;
  return true;
}

ParseError parse_frame(std::string_view token, LogLine& out) {
  const std::size_t hash = token.find('#');
  if (hash == std::string_view::npos) return ParseError::MissingSeparator;
  const std::string_view id_text = token.substr(0, hash);
  if (id_text.size() != 3 && id_text.size() != 8) return ParseError::BadId;
  std::uint32_t id = 0;
  for (char c : id_text) {
    const int value = hex_value(c);
    if (value < 0) return ParseError::BadId;
    id = (id << 4U) | static_cast<std::uint32_t>(value);
  }
  protocol::CanFrame& frame = out.frame;
  frame = protocol::CanFrame{};
  frame.extended = id_text.size() == 8;
  constexpr std::uint32_t kErrorFlag = 0x20000000U;  // CAN_ERR_FLAG, as candump -e writes error frames
  if (frame.extended && (id & kErrorFlag) != 0 && id <= 0x3FFFFFFFU) {
    out.error_frame = true;
    id &= ~kErrorFlag;
  }
  if ((!frame.extended && id > 0x7FFU) || (frame.extended && id > 0x1FFFFFFFU)) return ParseError::BadId;
  frame.id = id;
  std::string_view data = token.substr(hash + 1);
  std::size_t max_data = protocol::kClassicMaxData;
  if (!data.empty() && data.front() == '#') {
    data.remove_prefix(1);
    if (data.empty()) return ParseError::BadFdFlags;
    const int flags = hex_value(data.front());
    if (flags < 0) return ParseError::BadFdFlags;
    frame.format = protocol::FrameFormat::Fd;
    frame.fd_flags = static_cast<std::uint8_t>(flags);
    data.remove_prefix(1);
    max_data = protocol::kFdMaxData;
  } else if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) {
    out.remote = true;
    data.remove_prefix(1);
    // Optional DLC digit of a remote frame.
    if (data.size() == 1 && data.front() >= '0' && data.front() <= '8') {
      frame.length = static_cast<std::uint8_t>(data.front() - '0');
      return ParseError::None;
    }
    return data.empty() ? ParseError::None : ParseError::BadData;
  }
  if (data.size() % 2 != 0) return ParseError::BadData;
  if (data.size() / 2 > max_data) return ParseError::TooLong;
  for (std::size_t i = 0; i < data.size(); i += 2) {
    const int high = hex_value(data[i]);
    const int low = hex_value(data[i + 1]);
    if (high < 0 || low < 0) return ParseError::BadData;
    frame.data[i / 2] = static_cast<std::uint8_t>((high << 4) | low);
  }
  frame.length = static_cast<std::uint8_t>(data.size() / 2);
  if (frame.format == protocol::FrameFormat::Fd && !protocol::is_valid_fd_length(frame.length)) {
    return ParseError::BadFdLength;
  }
  return ParseError::None;
}

}  // namespace

const char* describe(ParseError error) {
  switch (error) {
    case ParseError::None:
      return "ok";
    case ParseError::Empty:
      return "empty line";
    case ParseError::BadTimestamp:
      return "bad timestamp (expected '(seconds.fraction)')";
    case ParseError::MissingFrame:
      return "no frame after the interface name";
    case ParseError::BadId:
      return "bad CAN id (3 hex digits up to 7FF, or 8 up to 1FFFFFFF)";
    case ParseError::MissingSeparator:
      return "no '#' between id and data";
    case ParseError::BadFdFlags:
      return "bad CAN FD flags nibble after '##'";
    case ParseError::BadData:
      return "bad data (hex digits in pairs expected)";
    case ParseError::TooLong:
      return "too many data bytes for the frame format";
    case ParseError::BadFdLength:
      return "CAN FD data length is not 0-8, 12, 16, 20, 24, 32, 48 or 64";
    case ParseError::TrailingGarbage:
      return "unexpected text after the frame";
    case ParseError::LineTooLong:
      return "line too long for a candump log";
    case ParseError::NulByte:
      return "a NUL byte in the line (binary data in a text log)";
    case ParseError::LongInterface:
      return "interface name longer than 64 bytes";
  }
  return "unknown error";
}

std::string printable_excerpt(std::string_view line, std::size_t most) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < line.size() && i < most; ++i) {
    const auto byte = static_cast<unsigned char>(line[i]);
    if (byte >= 0x20 && byte < 0x7F && byte != '\\') {
      out += static_cast<char>(byte);
    } else {
      out += byte == '\\' ? std::string("\\\\") : std::string{'\\', 'x', kHex[byte >> 4], kHex[byte & 0xF]};
    }
  }
  if (line.size() > most) out += "...";
  return out;
}

ParseError parse_line(std::string_view line, LogLine& out) {
  out = LogLine{};
  if (line.size() > kMaxLineBytes) return ParseError::LineTooLong;
  if (line.find('\0') != std::string_view::npos) return ParseError::NulByte;
  std::string_view rest = trim(line);
  if (rest.empty() || rest.front() == '#') return ParseError::Empty;
  std::string_view token = next_token(rest);
  if (token.front() == '(') {
    if (!parse_timestamp(token, out.timestamp_ns)) return ParseError::BadTimestamp;
    out.has_timestamp = true;
    out.interface = std::string(next_token(rest));
    if (out.interface.empty()) return ParseError::MissingFrame;
    if (out.interface.size() > kMaxInterfaceBytes) return ParseError::LongInterface;
    token = next_token(rest);
    if (token.empty()) return ParseError::MissingFrame;
  }
  const ParseError error = parse_frame(token, out);
  if (error != ParseError::None) return error;
  // can-utils with -x appends a direction marker (R or T); anything else is an error.
  const std::string_view tail = next_token(rest);
  if (!tail.empty() && tail != "R" && tail != "T") return ParseError::TrailingGarbage;
  if (!next_token(rest).empty()) return ParseError::TrailingGarbage;
  return ParseError::None;
}

bool count_line(ParseError error, const LogLine& line, LineCounts& counts) {
  if (error == ParseError::Empty) {
    ++counts.blank_lines;
    return false;
  }
  if (error != ParseError::None) {
    ++counts.malformed_lines;
    return false;
  }
  if (line.error_frame) {
    ++counts.error_frames;
    return false;
  }
  if (line.remote) {
    ++counts.remote_frames;
    return false;
  }
  ++counts.data_frames;
  if (line.frame.format == protocol::FrameFormat::Fd) {
    ++counts.fd_frames;
    if ((line.frame.fd_flags & 0x02U) != 0) ++counts.fd_error_state;  // CANFD_ESI
  }
  return true;
}

std::string format_line(std::int64_t timestamp_ns, std::string_view interface, const protocol::CanFrame& frame) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string line;
  line.reserve(40 + 2U * frame.length);
  char head[48];
  const std::int64_t seconds = timestamp_ns / 1000000000;
  const std::int64_t micros = (timestamp_ns % 1000000000) / 1000;
  std::snprintf(head, sizeof head, "(%lld.%06lld) ", static_cast<long long>(seconds), static_cast<long long>(micros));
  line += head;
  line += interface;
  line += ' ';
  std::snprintf(head, sizeof head, frame.extended ? "%08X" : "%03X", frame.id);
  line += head;
  line += '#';
  if (frame.format == protocol::FrameFormat::Fd) {
    line += '#';
    line += kHex[frame.fd_flags & 0x0FU];
  }
  for (std::size_t i = 0; i < frame.length; ++i) {
    line += kHex[frame.data[i] >> 4U];
    line += kHex[frame.data[i] & 0x0FU];
  }
  return line;
}

}  // namespace vimu::drivers::candump
