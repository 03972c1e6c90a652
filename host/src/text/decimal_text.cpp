#include "vimu/host/text/decimal_text.hpp"

#include <array>
#include <cstdint>
#include <cstdlib>

namespace vimu::host::text {
namespace {

__extension__ typedef __int128 Int128;
constexpr int kMaxDigits = 18;
constexpr int kMaxExponent = 100000;  // beyond: not a value a record holds

constexpr int kMaxExactPowerOfTen = 22;  // 10^22 = 2^22 5^22 with 5^22 < 2^53: exact in a double
constexpr std::int64_t kMaxExactDigits = std::int64_t{1} << 53;

constexpr std::array<std::int64_t, 19> kPowersOfTen = [] {
  std::array<std::int64_t, 19> powers{};
  std::int64_t value = 1;
  for (auto& p : powers) {
    p = value;
    if (value <= INT64_MAX / 10) value *= 10;
  }
  return powers;
}();

Int128 power_of_ten(int n) {
  if (n < static_cast<int>(kPowersOfTen.size())) return kPowersOfTen[static_cast<std::size_t>(n)];
  Int128 value = kPowersOfTen.back();
  for (int i = static_cast<int>(kPowersOfTen.size()) - 1; i < n; ++i) value *= 10;
  return value;
}

constexpr std::array<double, kMaxExactPowerOfTen + 1> kExactPowersOfTen = [] {
  std::array<double, kMaxExactPowerOfTen + 1> powers{};
  double value = 1;
  for (auto& p : powers) {
    p = value;
    value *= 10;
  }
  return powers;
}();

// The mantissa as its digits are read: the first kMaxDigits significant ones kept, the first
// one dropped deciding the rounding.
struct Mantissa {
  std::int64_t digits = 0;
  int kept = 0, exponent = 0, seen = 0;
  bool round_up = false;
};

// The run of digits at p (the integer part, or the fraction after the point), one tight loop
// per kind of digit: leading zeros, kept digits, dropped digits.
void scan_digits(const char*& p, const char* end, Mantissa& m, bool fraction) {
  if (m.kept == 0) {
    for (; p != end && *p == '0'; ++p) {  // leading zeros carry no digit, only place
      ++m.seen;
      if (fraction) --m.exponent;
    }
  }
  for (; p != end && m.kept < kMaxDigits; ++p) {
    const auto digit = static_cast<unsigned>(*p - '0');
    if (digit > 9) return;
    m.digits = m.digits * 10 + static_cast<std::int64_t>(digit);
    ++m.kept;
    ++m.seen;
    if (fraction) --m.exponent;
  }
  for (; p != end; ++p) {
    const auto digit = static_cast<unsigned>(*p - '0');
    if (digit > 9) return;
    if (m.kept == kMaxDigits) m.round_up = digit >= 5;
    m.kept = kMaxDigits + 1;
    ++m.seen;
    if (!fraction) ++m.exponent;
  }
}

}  // namespace

DecimalText parse_decimal_prefix(const char*& p, const char* end) {
  DecimalText out;
  bool negative = false;
  if (p != end && (*p == '+' || *p == '-')) negative = *p++ == '-';
  Mantissa m;
  scan_digits(p, end, m, false);
  if (p != end && *p == '.') {
    ++p;
    scan_digits(p, end, m, true);
  }
  if (m.seen == 0) return out;
  if (p != end && (*p == 'e' || *p == 'E')) {
    ++p;
    bool exponent_negative = false;
    if (p != end && (*p == '+' || *p == '-')) exponent_negative = *p++ == '-';
    int written = 0, count = 0;
    for (; p != end && *p >= '0' && *p <= '9'; ++p, ++count) {
      if (written < kMaxExponent) written = written * 10 + (*p - '0');
    }
    if (count == 0 || written >= kMaxExponent) return out;
    m.exponent += exponent_negative ? -written : written;
  }
  if (m.round_up) ++m.digits;  // 10^18 at most: still an int64
  out.exact = true;
  out.digits = negative ? -m.digits : m.digits;
  out.exponent = m.digits == 0 ? 0 : m.exponent;
  return out;
}

DecimalText parse_decimal(std::string_view text) {
  const char* p = text.data();
  const char* const end = p + text.size();
  const DecimalText out = parse_decimal_prefix(p, end);
  return p == end ? out : DecimalText{};
}

std::optional<std::int64_t> decimal_in_units_scaled(const DecimalText& value, int unit_exponent) {
  const long shift = static_cast<long>(value.exponent) - unit_exponent;
  if (value.digits == 0) return 0;
  Int128 result = 0;
  if (shift >= 0) {
    if (shift > 19) return std::nullopt;
    result = Int128{value.digits} * power_of_ten(static_cast<int>(shift));
  } else {
    if (shift < -38) return 0;
    const Int128 divisor = power_of_ten(static_cast<int>(-shift));
    const Int128 magnitude = value.digits < 0 ? -Int128{value.digits} : Int128{value.digits};
    const Int128 rounded = (magnitude + divisor / 2) / divisor;
    result = value.digits < 0 ? -rounded : rounded;
  }
  if (result > INT64_MAX || result < -INT64_MAX) return std::nullopt;
  return static_cast<std::int64_t>(result);
}

std::optional<double> exact_double(const DecimalText& value) {
  if (!value.exact || value.digits == 0 || value.digits >= kMaxExactDigits || value.digits <= -kMaxExactDigits) return std::nullopt;
  if (value.exponent < -kMaxExactPowerOfTen || value.exponent > kMaxExactPowerOfTen) return std::nullopt;
  const auto digits = static_cast<double>(value.digits);  // exact below 2^53
  return value.exponent >= 0 ? digits * kExactPowersOfTen[static_cast<std::size_t>(value.exponent)]
                             : digits / kExactPowersOfTen[static_cast<std::size_t>(-value.exponent)];
}

}  // namespace vimu::host::text
