// candump -L line format: round trip and every parse error.
#include <gtest/gtest.h>

#include <iterator>
#include <string>

#include "vimu/drivers/candump_log.hpp"

namespace vimu {
namespace {

using drivers::candump::count_line;
using drivers::candump::format_line;
using drivers::candump::kMaxInterfaceBytes;
using drivers::candump::LineCounts;
using drivers::candump::LogLine;
using drivers::candump::parse_line;
using drivers::candump::ParseError;

TEST(Candump, ParsesClassicFdRemoteAndBare) {
  LogLine line;
  ASSERT_EQ(parse_line("(1700000000.123456) vcan0 123#DEADBEEF", line), ParseError::None);
  EXPECT_TRUE(line.has_timestamp);
  EXPECT_EQ(line.timestamp_ns, 1700000000123456000LL);
  EXPECT_EQ(line.interface, "vcan0");
  EXPECT_EQ(line.frame.id, 0x123U);
  EXPECT_FALSE(line.frame.extended);
  EXPECT_EQ(line.frame.length, 4);
  EXPECT_EQ(line.frame.data[0], 0xDE);
  EXPECT_EQ(line.frame.data[3], 0xEF);

  ASSERT_EQ(parse_line("(1.5) can0 12345678#01", line), ParseError::None);
  EXPECT_EQ(line.timestamp_ns, 1500000000LL);
  EXPECT_TRUE(line.frame.extended);
  EXPECT_EQ(line.frame.id, 0x12345678U);

  ASSERT_EQ(parse_line("(0.000001) vcan0 140##1" + std::string(96, 'A'), line), ParseError::None);
  EXPECT_EQ(line.frame.format, protocol::FrameFormat::Fd);
  EXPECT_EQ(line.frame.fd_flags, 1);
  EXPECT_EQ(line.frame.length, 48);

  ASSERT_EQ(parse_line("123#R", line), ParseError::None);
  EXPECT_TRUE(line.remote);
  EXPECT_FALSE(line.has_timestamp);
  ASSERT_EQ(parse_line("7FF#", line), ParseError::None);
  EXPECT_EQ(line.frame.length, 0);
  EXPECT_EQ(parse_line("(1.000000) vcan0 123#00 R", line), ParseError::None);
}

TEST(Candump, Errors) {
  LogLine line;
  EXPECT_EQ(parse_line("", line), ParseError::Empty);
  EXPECT_EQ(parse_line("   # a comment", line), ParseError::Empty);
  EXPECT_EQ(parse_line("(17x.1) vcan0 123#00", line), ParseError::BadTimestamp);
  EXPECT_EQ(parse_line("(1700000000) vcan0 123#00", line), ParseError::BadTimestamp);
  EXPECT_EQ(parse_line("(99999999999.1) vcan0 123#00", line), ParseError::BadTimestamp);
  // Found by fuzz_candump_line: 9.7e9 s overflows int64 nanoseconds.
  EXPECT_EQ(parse_line("(9700000000.123456) vcan0 123#00", line), ParseError::BadTimestamp);
  EXPECT_EQ(parse_line("(9223372035.999999) vcan0 123#00", line), ParseError::None);
  EXPECT_EQ(parse_line("(1.1) vcan0", line), ParseError::MissingFrame);
  EXPECT_EQ(parse_line("(1.1)", line), ParseError::MissingFrame);
  EXPECT_EQ(parse_line("800#00", line), ParseError::BadId);
  EXPECT_EQ(parse_line("12#00", line), ParseError::BadId);
  EXPECT_EQ(parse_line("12G#00", line), ParseError::BadId);
  EXPECT_EQ(parse_line("40000000#00", line), ParseError::BadId);
  EXPECT_EQ(parse_line("123.00", line), ParseError::MissingSeparator);
  EXPECT_EQ(parse_line("123##", line), ParseError::BadFdFlags);
  EXPECT_EQ(parse_line("123##X00", line), ParseError::BadFdFlags);
  EXPECT_EQ(parse_line("123#0", line), ParseError::BadData);
  EXPECT_EQ(parse_line("123#0G", line), ParseError::BadData);
  EXPECT_EQ(parse_line("123#000000000000000000", line), ParseError::TooLong);
  EXPECT_EQ(parse_line("123##0" + std::string(130, '0'), line), ParseError::TooLong);
  EXPECT_EQ(parse_line("123##0" + std::string(18, '0'), line), ParseError::BadFdLength);
  EXPECT_EQ(parse_line("(1.1) vcan0 123#00 extra", line), ParseError::TrailingGarbage);
  EXPECT_EQ(parse_line("123#RX", line), ParseError::BadData);
  for (auto error : {ParseError::BadId, ParseError::TooLong, ParseError::TrailingGarbage}) {
    EXPECT_STRNE(drivers::candump::describe(error), "unknown error");
  }
}

// A message quoting a line of a binary file shows its bytes escaped, never raw, and cut.
TEST(Candump, PrintableExcerptEscapesEveryNonPrintingByte) {
  using drivers::candump::printable_excerpt;
  EXPECT_EQ(printable_excerpt("(1.0) vcan0 123#00"), "(1.0) vcan0 123#00");
  EXPECT_EQ(printable_excerpt(std::string("a\x00"
                                          "b\x1b[2J\x7f\xff\\",
                                          10)),
            "a\\x00b\\x1b[2J\\x7f\\xff\\\\");
  const std::string all = [] {
    std::string bytes;
    for (int b = 0; b < 256; ++b) bytes += static_cast<char>(b);
    return bytes;
  }();
  const std::string shown = printable_excerpt(all, 256);
  for (const char c : shown) EXPECT_TRUE(c >= 0x20 && c < 0x7F) << static_cast<int>(c);
  EXPECT_EQ(shown.size(), 95U + 161U * 4U + 1U);  // 94 printable + '\\' as two, 161 as \xNN
  EXPECT_EQ(printable_excerpt(std::string(100, 'x'), 80), std::string(80, 'x') + "...");
}

TEST(Candump, FormatThenParseIsIdentity) {
  protocol::CanFrame frame;
  frame.id = 0x1A2;
  frame.length = 8;
  for (std::uint8_t i = 0; i < 8; ++i) frame.data[i] = static_cast<std::uint8_t>(i * 37);
  const std::string text = drivers::candump::format_line(1700000123456789000LL, "vcan0", frame);
  EXPECT_EQ(text, "(1700000123.456789) vcan0 1A2#00254A6F94B9DE03");
  LogLine line;
  ASSERT_EQ(parse_line(text, line), ParseError::None);
  EXPECT_EQ(line.frame.id, frame.id);
  EXPECT_EQ(line.frame.data, frame.data);
  frame.format = protocol::FrameFormat::Fd;
  frame.fd_flags = 1;
  frame.length = 12;
  const std::string fd_text = drivers::candump::format_line(5000000, "can1", frame);
  EXPECT_EQ(fd_text.substr(0, 30), "(0.005000) can1 1A2##100254A6F");
  ASSERT_EQ(parse_line(fd_text, line), ParseError::None);
  EXPECT_EQ(line.frame.length, 12);
  EXPECT_EQ(line.frame.format, protocol::FrameFormat::Fd);
}

// Every line gets one verdict; error frames (candump -e) and remote frames are
// counted, never fatal, never handed on as data.
TEST(Candump, EveryLineOneVerdict) {
  LogLine line;
  LineCounts counts;
  const char* lines[] = {
      "(1.000000) vcan0 20000080#0000000000000000",  // error frame: controller problem (CAN_ERR_CRTL)
      "(1.000001) vcan0 100#R",                      // remote request
      "(1.000002) vcan0 100#R8",                     // remote request with its DLC
      "(1.000003) vcan0 101#0102",                   // data
      "(1.000004) vcan0 102##3AABB",                 // FD, BRS and ESI: data length 2 is valid FD
      "",                                            // blank
      "# a comment",                                 // comment
      "(1.000005) vcan0 zz#00",                      // malformed
  };
  std::size_t handed_on = 0;
  for (const char* text : lines) handed_on += count_line(parse_line(text, line), line, counts) ? 1U : 0U;
  EXPECT_EQ(handed_on, 2U);
  EXPECT_EQ(counts.error_frames, 1U);
  EXPECT_EQ(counts.remote_frames, 2U);
  EXPECT_EQ(counts.data_frames, 2U);
  EXPECT_EQ(counts.fd_frames, 1U);
  EXPECT_EQ(counts.fd_error_state, 1U);
  EXPECT_EQ(counts.blank_lines, 2U);
  EXPECT_EQ(counts.malformed_lines, 1U);
  EXPECT_EQ(counts.lines(), std::size(lines));

  ASSERT_EQ(parse_line("(1.0) vcan0 20000080#0000000000000000", line), ParseError::None);
  EXPECT_TRUE(line.error_frame);
  EXPECT_EQ(line.frame.id, 0x80U);  // the error class, without CAN_ERR_FLAG
  EXPECT_EQ(parse_line(std::string(600, '1'), line), ParseError::LineTooLong);
  EXPECT_EQ(parse_line(std::string("123#00\0", 8), line), ParseError::NulByte);
}

// Found by fuzz_candump_line: a 510-byte line with a long interface name and a short
// timestamp was accepted, and formatted back ("(7155.100000)") over the line limit.
TEST(Candump, EveryAcceptedLineFormatsBackWithinTheLineLimit) {
  LogLine line;
  const std::string longest_name(kMaxInterfaceBytes, 'n');
  EXPECT_EQ(parse_line("(1.1) " + longest_name + "x 123#00", line), ParseError::LongInterface);
  const std::string fd_data(128, 'A');
  ASSERT_EQ(parse_line("(9223372035.1) " + longest_name + " 1FFFFFFF##F" + fd_data, line), ParseError::None);
  const std::string again = format_line(line.timestamp_ns, line.interface, line.frame);
  EXPECT_EQ(again.size(), 1 + 10 + 1 + 6 + 2 + kMaxInterfaceBytes + 1 + 8 + 2 + 1 + 128);
  LogLine reparsed;
  ASSERT_EQ(parse_line(again, reparsed), ParseError::None);
  EXPECT_EQ(reparsed.interface, longest_name);
  EXPECT_EQ(reparsed.frame.data, line.frame.data);
}

}  // namespace
}  // namespace vimu
