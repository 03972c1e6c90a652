// host/text/line_reader: the lines of random texts (CRLF, blank and comment lines, lines that
// cross the reader's 64 KiB blocks, a torn last line) against a brute-force split, and every
// refusal (NUL byte, a line over the limit) at its line number.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "vimu/host/text/line_reader.hpp"

namespace vimu {
namespace {

using host::text::LineReader;
using host::text::TextError;

// Brute force: the complete lines (newline-terminated), CR stripped, BOM dropped from the first.
std::vector<std::string> reference_lines(const std::string& text, bool& torn) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  torn = false;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      torn = text.find_first_not_of(" \t\r", start) != std::string::npos && text[text.find_first_not_of(" \t\r", start)] != '#';
      break;
    }
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
    start = end + 1;
  }
  if (!lines.empty() && lines[0].rfind("\xEF\xBB\xBF", 0) == 0) lines[0].erase(0, 3);
  return lines;
}

TEST(LineReader, RandomTextsSplitAsTheBruteForceDoes) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    std::string text = trial % 3 == 0 ? "\xEF\xBB\xBF" : "";
    const int lines = 1 + static_cast<int>(rng() % 400);
    for (int i = 0; i < lines; ++i) {
      const auto kind = static_cast<unsigned>(rng() % 10);
      // Some lines long enough to cross a 64 KiB block boundary.
      const std::size_t length = kind == 0 ? 20000 + rng() % 45000 : rng() % 80;
      std::string line(length, 'a');
      for (char& c : line) c = static_cast<char>('0' + rng() % 40);
      if (kind == 1) line = "# comment " + line;
      if (kind == 2) line.clear();
      text += line + (kind == 3 ? "\r\n" : "\n");
    }
    if (trial % 2 == 1) text += "1,2,9.";  // a torn last line
    bool torn = false;
    const std::vector<std::string> expected = reference_lines(text, torn);
    std::istringstream in(text);
    LineReader reader(in, "t");
    std::vector<std::string> got;
    std::string_view line;
    while (reader.next_line(line)) got.emplace_back(line);
    ASSERT_EQ(got, expected) << "trial " << trial;
    EXPECT_EQ(reader.torn_lines(), torn ? 1U : 0U);
    EXPECT_EQ(reader.skipped_byte_order_mark(), trial % 3 == 0);
    EXPECT_EQ(reader.line_number(), expected.size() + (torn ? 1U : 0U));
  }
}

TEST(LineReader, DataLinesSkipBlankAndComments) {
  std::istringstream in("# head\n\n  \t\n1,2\n # indented comment\n3,4\n");
  LineReader reader(in, "t");
  std::string_view line;
  ASSERT_TRUE(reader.next_data_line(line));
  EXPECT_EQ(line, "1,2");
  EXPECT_EQ(reader.line_number(), 4U);
  ASSERT_TRUE(reader.next_data_line(line));
  EXPECT_EQ(line, "3,4");
  EXPECT_FALSE(reader.next_data_line(line));
  EXPECT_EQ(reader.torn_lines(), 0U);
}

TEST(LineReader, RefusesNulBytesAndOverlongLinesAtTheirLine) {
  {
    std::istringstream in(std::string("1,2\n3,\0 4\n", 10));
    LineReader reader(in, "f.csv");
    std::string_view line;
    ASSERT_TRUE(reader.next_line(line));
    try {
      reader.next_line(line);
      FAIL() << "a NUL byte was accepted";
    } catch (const TextError& error) {
      EXPECT_NE(std::string(error.what()).find("f.csv:2: a NUL byte"), std::string::npos) << error.what();
    }
  }
  {
    std::istringstream in("short\n" + std::string(200000, 'x'));  // an endless line without newline
    LineReader reader(in, "f.csv", 1000);
    std::string_view line;
    ASSERT_TRUE(reader.next_line(line));
    EXPECT_THROW(reader.next_line(line), TextError);
  }
  {
    std::istringstream in(std::string(1000, 'y') + "\n");  // exactly at the limit: accepted
    LineReader reader(in, "f.csv", 1000);
    std::string_view line;
    ASSERT_TRUE(reader.next_line(line));
    EXPECT_EQ(line.size(), 1000U);
  }
}

}  // namespace
}  // namespace vimu
