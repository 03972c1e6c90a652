#include "vimu/host/text/number_format.hpp"

#include <charconv>
#include <cmath>

namespace vimu::host::text {
namespace {

template <typename... Args>
void append_chars(std::string& out, Args... args) {
  char buffer[400];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, args...);
  out.append(buffer, result.ptr);
}

}  // namespace

void append_general(std::string& out, double value, int significant_digits) {
  append_chars(out, value, std::chars_format::general, significant_digits);
}

void append_fixed(std::string& out, double value, int decimals) {
  if (!std::isfinite(value) || std::fabs(value) > 1e300) {
    append_general(out, value, 17);
    return;
  }
  append_chars(out, value, std::chars_format::fixed, decimals);
}

void append_integer(std::string& out, std::int64_t value) { append_chars(out, value); }
void append_unsigned(std::string& out, std::uint64_t value) { append_chars(out, value); }

}  // namespace vimu::host::text
