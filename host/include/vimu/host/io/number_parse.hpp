#pragma once
// Numbers from the command line or a settings file: finite, within a stated range, and for
// integers exact (no sign wrap, no silent overflow). One parser for CLI and YAML, so a value
// is accepted or refused the same way wherever it comes from. The command line (tools/options)
// binds these to its options.
#include <charconv>
#include <cmath>
#include <concepts>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>

namespace vimu::host::io {

template <class T>
struct NumberRange {
  T min;
  T max;
};

// Why `text` is not a number of type T within `range` (empty when it is). `value` gets it.
// Decimal always (a leading 0 is not octal); hexadecimal with 0x only where `hex` says the
// option documents it.
template <class T>
std::string number_problem(std::string_view text, NumberRange<T> range, T& value, bool hex = false) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (text.empty()) return "is empty (a number is needed)";
  if (text.front() == '+') text.remove_prefix(1);
  const char* first = text.data();
  const char* last = text.data() + text.size();
  std::from_chars_result result{};
  if constexpr (std::is_floating_point_v<T>) {
    result = std::from_chars(first, last, value);
  } else {
    int base = 10;
    if (hex && text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
      base = 16;
      first += 2;
    }
    if (std::is_unsigned_v<T> && *first == '-') return fmt::format("'{}' is negative (at least {} is needed)", text, range.min);
    result = std::from_chars(first, last, value, base);
  }
  if (result.ec == std::errc::result_out_of_range) {
    return fmt::format("'{}' is too large (at most {} is allowed)", text, range.max);
  }
  if (result.ec != std::errc() || result.ptr != last) {
    return fmt::format("'{}' is not {}", text,
                       std::is_floating_point_v<T> ? "a number"
                       : hex                       ? "a whole number (decimal, or hex with 0x)"
                                                   : "a whole number (decimal digits)");
  }
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(value)) return fmt::format("'{}' is not a number (a finite number is needed)", text);
    if (std::isinf(value)) return fmt::format("'{}' is infinite (a finite number is needed)", text);
  }
  if (value < range.min || value > range.max) {
    return fmt::format("{} is out of range [{}, {}]", text, range.min, range.max);
  }
  return {};
}

// The value, or std::invalid_argument("NAME: problem").
template <class T>
T parse_number(const std::string& name, std::string_view text, NumberRange<T> range) {
  T value{};
  const std::string problem = number_problem(text, range, value);
  if (!problem.empty()) throw std::invalid_argument(name + " " + problem);
  return value;
}

// Sane maxima shared by the subcommands (a run of 30 days at 10 kHz is 2.6e10 samples).
inline constexpr double kMaxDuration_s = 30.0 * 86400.0;
inline constexpr std::uint64_t kMaxSamples = 30ULL * 86400ULL * 10000ULL;
inline constexpr double kMaxGravity_m_s2 = 100.0;

}  // namespace vimu::host::io
