// The boards' settings text (boards/common): every key, every refusal with the offending item,
// and decimal numbers at their limits against __int128 arithmetic (the parser has no divide, so
// the microcontroller links no 64-bit division for it).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "vimu/boards/board_settings.hpp"

namespace vimu::boards {
namespace {

SettingsResult parse(std::string_view text, BoardSettings& out) { return parse_board_settings(text, out); }

TEST(BoardSettings, EveryKeySetsItsField) {
  BoardSettings s;
  const SettingsResult r = parse("profile=bmi088 motion=course seed=11 count=20000 node=15 paced=1 errors=all", s);
  ASSERT_EQ(r.error, SettingsError::None);
  EXPECT_EQ(s.profile_id, firmware::find_profile("bmi088")->id);
  EXPECT_EQ(s.motion, firmware::MotionKind::Course);
  EXPECT_EQ(s.seed, 11U);
  EXPECT_EQ(s.count, 20000U);
  EXPECT_EQ(s.node, 15U);
  EXPECT_TRUE(s.paced);
  EXPECT_TRUE(s.every_error_term);
}

TEST(BoardSettings, TheTextEndsAtItsSizeANulOrErasedFlash) {
  for (const std::string& text :
       {std::string("seed=7"), std::string("seed=7\0seed=8", 13), std::string("seed=7\xff\xff seed=8"), std::string("  seed=7\t\r\n")}) {
    BoardSettings s;
    EXPECT_EQ(parse(text, s).error, SettingsError::None) << text;
    EXPECT_EQ(s.seed, 7U) << text;
  }
  BoardSettings s;
  EXPECT_EQ(parse("", s).error, SettingsError::None);  // every default
  EXPECT_EQ(s.seed, BoardSettings{}.seed);
}

TEST(BoardSettings, RefusalsNameTheItemAndLeaveTheSettingsUnchanged) {
  struct Case {
    const char* text;
    SettingsError error;
    const char* item;
  };
  for (const Case& c :
       {Case{"seed=1 bogus=2", SettingsError::UnknownKey, "bogus=2"}, Case{"seed=1 seed=2", SettingsError::Duplicate, "seed=2"},
        Case{"seed", SettingsError::NotKeyValue, "seed"}, Case{"=5", SettingsError::NotKeyValue, "=5"},
        Case{"motion=feed", SettingsError::BadValue, "motion=feed"}, Case{"profile=no-such", SettingsError::BadValue, "profile=no-such"},
        Case{"paced=yes", SettingsError::BadValue, "paced=yes"}, Case{"errors=some", SettingsError::BadValue, "errors=some"},
        Case{"node=16", SettingsError::BadValue, "node=16"}, Case{"node=-1", SettingsError::BadValue, "node=-1"},
        Case{"count=", SettingsError::BadValue, "count="}, Case{"count=1e3", SettingsError::BadValue, "count=1e3"},
        Case{"seed=+1", SettingsError::BadValue, "seed=+1"}}) {
    BoardSettings s;
    s.seed = 99;
    const SettingsResult r = parse(c.text, s);
    EXPECT_EQ(r.error, c.error) << c.text;
    EXPECT_EQ(r.item, c.item) << c.text;
    EXPECT_EQ(s.seed, 99U) << c.text << ": a refused text changes nothing";
    EXPECT_STRNE(describe(r.error), "ok");
  }
  BoardSettings s;
  EXPECT_EQ(parse(std::string(kMaxSettingsText + 1, ' '), s).error, SettingsError::TooLong);
}

// Decimal numbers: accepted exactly when they are at most the key's limit (seed, count: 2^64 - 1;
// node: 15). The reference compares the digits as text (leading zeros dropped: fewer than 20
// digits, or 20 that sort at most as 18446744073709551615) and converts with std::stoull. At most
// 20 characters are accepted, leading zeros included.
TEST(BoardSettings, NumbersAreExactUpToTheirLimits) {
  const std::string max = std::to_string(UINT64_MAX);  // 18446744073709551615
  std::vector<std::string> numbers = {"0",
                                      "00",
                                      "1",
                                      "9",
                                      "10",
                                      "15",
                                      "16",
                                      "99",
                                      "000000000000000000015",
                                      max,
                                      "18446744073709551616",
                                      "18446744073709551619",
                                      "18446744073709551620",
                                      "99999999999999999999",
                                      "184467440737095516150",
                                      "1844674407370955161",
                                      "18446744073709551610"};
  std::uint64_t state = 12345;
  for (int i = 0; i < 2000; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    numbers.push_back(std::to_string(state >> (state % 64U)));
    numbers.push_back(std::to_string(state % 100U));
  }
  for (const std::string& digits : numbers) {
    const std::size_t first = digits.find_first_not_of('0');
    const std::string significant = first == std::string::npos ? "0" : digits.substr(first);
    const bool fits = digits.size() <= 20 && (significant.size() < max.size() || (significant.size() == max.size() && significant <= max));
    const std::uint64_t value = fits ? std::stoull(digits) : 0;
    BoardSettings s;
    EXPECT_EQ(parse("count=" + digits, s).error == SettingsError::None, fits) << digits;
    if (fits) {
      EXPECT_EQ(s.count, value) << digits;
    }
    const bool node_fits = fits && value <= 15U;
    EXPECT_EQ(parse("node=" + digits, s).error == SettingsError::None, node_fits) << digits;
    if (node_fits) {
      EXPECT_EQ(s.node, value) << digits;
    }
  }
}

}  // namespace
}  // namespace vimu::boards
