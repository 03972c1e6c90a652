#pragma once
// Numbers to text for the host's logs and sinks, with std::to_chars: the shortest exact
// form of printf's %.*g / %.*f (byte for byte what fmt's {:.Ng} / {:.Nf} write), no locale.
#include <cstdint>
#include <string>

namespace vimu::host::text {

void append_general(std::string& out, double value, int significant_digits);  // %.*g
void append_fixed(std::string& out, double value, int decimals);              // %.*f
void append_integer(std::string& out, std::int64_t value);
void append_unsigned(std::string& out, std::uint64_t value);

inline std::string general(double value, int significant_digits) {
  std::string out;
  append_general(out, value, significant_digits);
  return out;
}

}  // namespace vimu::host::text
