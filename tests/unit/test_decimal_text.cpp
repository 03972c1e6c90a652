// Decimal text: parse_decimal against the previous implementation (kept verbatim in
// tests/unit/reference) on every kind of input, and exact_double against std::from_chars.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "reference/previous_decimal_text.hpp"
#include "vimu/host/text/decimal_text.hpp"

namespace vimu::host::text {
namespace {

void expect_same(const std::string& text) {
  const DecimalText now = parse_decimal(text);
  const DecimalText before = tests::previous::parse_decimal(text);
  EXPECT_EQ(now.exact, before.exact) << "'" << text << "'";
  EXPECT_EQ(now.digits, before.digits) << "'" << text << "'";
  EXPECT_EQ(now.exponent, before.exponent) << "'" << text << "'";
}

TEST(DecimalText, EqualsThePreviousParserOnEdgeCases) {
  for (const char* text : {"",
                           "+",
                           "-",
                           ".",
                           "-.",
                           "0",
                           "-0",
                           "0.0",
                           "-0.000",
                           "00012.3400",
                           ".5",
                           "5.",
                           "-.5e3",
                           "1e",
                           "1e+",
                           "1e-5",
                           "1E5",
                           "1e99999",
                           "1e100000",
                           "1.2.3",
                           "1..2",
                           "12a",
                           " 1",
                           "1 ",
                           "+-1",
                           "-+1",
                           "++1",
                           "inf",
                           "nan",
                           "0x10",
                           "1e5.5",
                           "123456789012345678",
                           "1234567890123456789",
                           "12345678901234567891234",
                           "0.000000000000000000012345",
                           "99999999999999999999",
                           "99999999999999999949",
                           "1234567890.1234567890123",
                           "-0.123456789",
                           "9.99999999999999999999e-1",
                           "00000000000000000000000001",
                           "1.000000000000000000000000001"}) {
    expect_same(text);
  }
}

TEST(DecimalText, EqualsThePreviousParserOnRandomText) {
  std::mt19937_64 rng(5);
  const std::string alphabet = "0123456789000000.-+eE x";
  std::uniform_int_distribution<std::size_t> length(0, 30), letter(0, alphabet.size() - 1);
  for (int i = 0; i < 200000; ++i) {
    std::string text(length(rng), ' ');
    for (char& c : text) c = alphabet[letter(rng)];
    expect_same(text);
  }
  // Well-formed numbers of every length and magnitude.
  std::uniform_int_distribution<int> digits(1, 25), point(0, 25), exponent(-40, 40), coin(0, 1);
  for (int i = 0; i < 200000; ++i) {
    std::string text(coin(rng) ? "-" : "");
    const int n = digits(rng), at = point(rng);
    for (int k = 0; k < n; ++k) {
      if (k == at) text += '.';
      text += static_cast<char>('0' + rng() % 10);
    }
    if (coin(rng)) {
      text += 'e';
      text += std::to_string(exponent(rng));
    }
    expect_same(text);
  }
}

TEST(DecimalText, ExactDoubleIsWhatFromCharsReads) {
  std::mt19937_64 rng(6);
  std::uniform_int_distribution<int> digits(1, 17), exponent(-24, 24), coin(0, 1);
  int fast = 0;
  for (int i = 0; i < 200000; ++i) {
    std::string text(coin(rng) ? "-" : "");
    const int n = digits(rng);
    for (int k = 0; k < n; ++k) text += static_cast<char>('0' + rng() % 10);
    text += 'e';
    text += std::to_string(exponent(rng));
    const std::optional<double> exact = exact_double(parse_decimal(text));
    if (!exact) continue;
    ++fast;
    double reference = 0;
    std::from_chars(text.data(), text.data() + text.size(), reference);
    EXPECT_EQ(std::memcmp(&*exact, &reference, sizeof reference), 0) << text;
  }
  EXPECT_GT(fast, 100000);                            // the fast path is taken for most of these
  EXPECT_FALSE(exact_double(parse_decimal("-0.0")));  // zero's sign: left to from_chars
  EXPECT_FALSE(exact_double(parse_decimal("1e23")));
  EXPECT_FALSE(exact_double(parse_decimal("12345678901234567")));  // beyond 2^53
}

}  // namespace
}  // namespace vimu::host::text
