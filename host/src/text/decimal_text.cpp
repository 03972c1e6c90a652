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

}  // namespace

DecimalText parse_decimal(std::string_view text) {
  DecimalText out;
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  std::int64_t digits = 0;
  int kept = 0, exponent = 0, seen = 0;
  bool round_up = false, point = false;
  for (; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '.' && !point) {
      point = true;
      continue;
    }
    if (ch < '0' || ch > '9') break;
    ++seen;
    if (kept == 0 && ch == '0') {  // leading zeros carry no digit, only place
      if (point) --exponent;
      continue;
    }
    if (kept < kMaxDigits) {
      digits = digits * 10 + (ch - '0');
      ++kept;
      if (point) --exponent;
    } else {
      if (kept == kMaxDigits) round_up = ch >= '5';  // the first dropped digit decides
      kept = kMaxDigits + 1;
      if (!point) ++exponent;
    }
  }
  if (seen == 0) return out;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool exponent_negative = false;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) exponent_negative = text[i++] == '-';
    int written = 0, count = 0;
    for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++count) {
      if (written < kMaxExponent) written = written * 10 + (text[i] - '0');
    }
    if (count == 0 || written >= kMaxExponent) return out;
    exponent += exponent_negative ? -written : written;
  }
  if (i != text.size()) return out;
  if (round_up) ++digits;  // 10^18 at most: still an int64
  out.exact = true;
  out.digits = negative ? -digits : digits;
  out.exponent = digits == 0 ? 0 : exponent;
  return out;
}

std::optional<std::int64_t> decimal_in_units(const DecimalText& value, int unit_exponent) {
  const long shift = static_cast<long>(value.exponent) - unit_exponent;
  if (value.digits == 0) return 0;
  if (shift == 0) return value.digits;  // the common case: written at the unit (|digits| <= 10^18)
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
