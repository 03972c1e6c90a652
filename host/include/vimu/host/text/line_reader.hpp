#pragma once
// Lines of a text input, the same way for every reader (CSV, TUM, EuRoC, candump logs):
// - a line longer than max_line_bytes is an error (an endless line must not fill memory);
// - a NUL byte inside a line is an error (it would cut a number short in a C parser);
// - a UTF-8 byte-order mark before the first line is skipped;
// - a '\r' before the '\n' (a Windows line end) is dropped;
// - the last line without a newline is "torn": the writer was cut off, so even a line that
//   parses may be short. Callers skip it and report it (torn_lines()).
#include <array>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace vimu::host::text {

struct TextError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kMaxLineBytes = 64 * 1024;

class LineReader {
 public:
  // `name` prefixes messages ("name:line: ...").
  LineReader(std::istream& in, std::string name, std::size_t max_line_bytes = kMaxLineBytes)
      : in_(in), name_(std::move(name)), max_line_bytes_(max_line_bytes) {}

  // The next complete line that is not blank or a '#' comment; false at the end (a torn last
  // line is counted, not returned). Throws TextError for a too-long line, a NUL byte or a
  // read error. `line` stays valid until the next call.
  bool next_data_line(std::string_view& line);
  // Any next complete line, blank and comment lines included.
  bool next_line(std::string_view& line);

  std::uint64_t line_number() const { return line_number_; }
  std::uint64_t torn_lines() const { return torn_lines_; }
  bool skipped_byte_order_mark() const { return skipped_bom_; }
  const std::string& name() const { return name_; }
  // "name:LINE: " for messages about the current line.
  std::string where() const { return name_ + ":" + std::to_string(line_number_) + ": "; }
  // A note for the report when the last line was torn (empty otherwise).
  std::string torn_note() const;

 private:
  bool fill();  // the next block of the stream into buffer_; false at its end

  std::istream& in_;
  std::string name_;
  std::size_t max_line_bytes_;
  std::string line_;  // a line that spans blocks; a line inside one block is viewed in place
  std::array<char, 1U << 16> buffer_{};
  std::size_t begin_ = 0, end_ = 0;
  bool at_end_ = false;
  std::uint64_t line_number_ = 0;
  std::uint64_t torn_lines_ = 0;
  bool skipped_bom_ = false;
};

// True for blank lines and '#' comments.
bool is_blank_or_comment(std::string_view line);

}  // namespace vimu::host::text
