#include "vimu/host/text/line_reader.hpp"

namespace vimu::host::text {

bool is_blank_or_comment(std::string_view line) {
  for (const char c : line) {
    if (c == ' ' || c == '\t' || c == '\r') continue;
    return c == '#';
  }
  return true;
}

bool LineReader::next_line(std::string_view& line) {
  line_.clear();
  std::streambuf* buffer = in_.rdbuf();
  bool newline = false;
  bool any = false;
  for (;;) {
    const int c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof()) break;
    any = true;
    if (c == '\n') {
      newline = true;
      break;
    }
    if (c == '\0') {
      ++line_number_;
      throw TextError(where() + "a NUL byte in the line (binary data, or a file that is not text)");
    }
    if (line_.size() >= max_line_bytes_) {
      ++line_number_;
      throw TextError(where() + "line longer than " + std::to_string(max_line_bytes_) + " bytes (not a text file of records?)");
    }
    line_.push_back(static_cast<char>(c));
  }
  if (in_.bad()) throw TextError(name_ + ": read error");
  if (!any) {
    in_.setstate(std::ios::eofbit);
    return false;
  }
  ++line_number_;
  if (line_number_ == 1 && line_.rfind("\xEF\xBB\xBF", 0) == 0) {
    line_.erase(0, 3);
    skipped_bom_ = true;
  }
  if (!newline) {
    in_.setstate(std::ios::eofbit);
    if (!is_blank_or_comment(line_)) ++torn_lines_;
    return false;
  }
  if (!line_.empty() && line_.back() == '\r') line_.pop_back();
  line = line_;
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
