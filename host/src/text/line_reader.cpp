#include "vimu/host/text/line_reader.hpp"

#include <cstring>

namespace vimu::host::text {

bool is_blank_or_comment(std::string_view line) {
  for (const char c : line) {
    if (c == ' ' || c == '\t' || c == '\r') continue;
    return c == '#';
  }
  return true;
}

bool LineReader::fill() {
  if (at_end_) return false;
  const std::streamsize got = in_.rdbuf()->sgetn(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  if (got <= 0) {
    at_end_ = true;
    in_.setstate(std::ios::eofbit);
    return false;
  }
  begin_ = 0;
  end_ = static_cast<std::size_t>(got);
  return true;
}

bool LineReader::next_line(std::string_view& line) {
  // Blocks are scanned with memchr; a line inside one block is returned as a view into it.
  line_.clear();
  std::string_view text;
  bool newline = false;
  bool spans_blocks = false;
  for (;;) {
    if (begin_ == end_ && !fill()) break;
    const char* start = buffer_.data() + begin_;
    const std::size_t available = end_ - begin_;
    const auto* found = static_cast<const char*>(std::memchr(start, '\n', available));
    const std::size_t take = found != nullptr ? static_cast<std::size_t>(found - start) : available;
    const std::size_t length = line_.size() + take;
    if (std::memchr(start, '\0', take) != nullptr) {
      ++line_number_;
      throw TextError(where() + "a NUL byte in the line (binary data, or a file that is not text)");
    }
    if (length > max_line_bytes_) {
      ++line_number_;
      throw TextError(where() + "line longer than " + std::to_string(max_line_bytes_) + " bytes (not a text file of records?)");
    }
    begin_ += take;
    if (found != nullptr && !spans_blocks) {
      text = std::string_view(start, take);
    } else {
      line_.append(start, take);
      spans_blocks = true;
    }
    if (found != nullptr) {
      ++begin_;
      newline = true;
      break;
    }
  }
  if (spans_blocks) text = line_;
  if (!newline && text.empty() && !spans_blocks) return false;  // the end, nothing left
  ++line_number_;
  if (line_number_ == 1 && text.substr(0, 3) == "\xEF\xBB\xBF") {
    text.remove_prefix(3);
    skipped_bom_ = true;
  }
  if (!newline) {
    if (!is_blank_or_comment(text)) ++torn_lines_;
    return false;
  }
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  line = text;
  return true;
}

bool LineReader::next_data_line(std::string_view& line) {
  while (next_line(line)) {
    if (!is_blank_or_comment(line)) return true;
  }
  return false;
}

std::string LineReader::torn_note() const {
  if (torn_lines_ == 0) return {};
  return name_ + ":" + std::to_string(line_number_) + ": torn last line skipped (no newline after it: a writer cut off)";
}

}  // namespace vimu::host::text
