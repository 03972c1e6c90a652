// parse_decimal as it was before the specialised digit loops (commit 6ce391c), kept verbatim as
// the reference the new one must equal on every input.
#include "previous_decimal_text.hpp"

namespace vimu::tests::previous {
namespace {

constexpr int kMaxDigits = 18;
constexpr int kMaxExponent = 100000;

}  // namespace

using host::text::DecimalText;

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

}  // namespace vimu::tests::previous
