#pragma once
// Decimal text read as the integer it spells: "-1.0000123456789012e-08" is
// -10000123456789012 x 10^-24, with no binary rounding, so that a series and the same series
// written at another power of ten become the same integers (docs/allan.md, any scale).
#include <cstdint>
#include <optional>
#include <string_view>

namespace vimu::host::text {

struct DecimalText {
  bool exact = false;       // false: not plain decimal (then use the binary value)
  std::int64_t digits = 0;  // the value is digits x 10^exponent; at most 18 significant digits
  int exponent = 0;         // (further digits are rounded half away from zero)
};

DecimalText parse_decimal(std::string_view text);
// The decimal at the start of [p, end), p left after it: the caller checks what follows (a
// field separator, for readers that split and parse in one pass).
DecimalText parse_decimal_prefix(const char*& p, const char* end);

// The value in units of 10^unit_exponent, rounded half away from zero; nullopt when it does
// not fit an int64.
std::optional<std::int64_t> decimal_in_units_scaled(const DecimalText& value, int unit_exponent);
inline std::optional<std::int64_t> decimal_in_units(const DecimalText& value, int unit_exponent) {
  if (value.digits == 0) return 0;
  if (value.exponent == unit_exponent) return value.digits;  // the common case: written at the unit (|digits| <= 10^18)
  return decimal_in_units_scaled(value, unit_exponent);
}

// The nearest double, when one IEEE operation on exact operands gives it (digits below 2^53,
// a power of ten up to 10^22: Clinger's fast path, so the value from_chars returns); nullopt
// otherwise (and for zero, whose sign the text decides).
std::optional<double> exact_double(const DecimalText& value);

}  // namespace vimu::host::text
