// The run-time copies of the portable 128-bit operations (see wide_integer.hpp). Only a build
// without a native __int128 calls them; the x86 build compiles them for its cross-check.
#include "vimu/firmware/math/wide_integer.hpp"

#include "vimu/firmware/math/fixed_point.hpp"

namespace vimu::firmware::wide::detail {

Pair multiply_runtime(Pair a, Pair b) { return multiply_inline(a, b); }  // (the 64-bit case is inline)

// Restoring division over the 128 bits in four words: slower than the compile-time version's
// digit loops, but with a frame of a few words (every run-time use is in configuration or a rare
// path, and on a microcontroller the stack bound is what counts). Same quotient and remainder.
Division divide_unsigned_runtime(Pair n, Pair d) {
  if ((d.high | d.low) == 0) return {{}, n};
  if ((n.high | d.high) == 0) {  // without a library call (fixed_point.hpp: divide_words)
    const std::uint64_t quotient = divide_words(n.low, d.low);
    return {{quotient, 0}, {n.low - quotient * d.low, 0}};
  }
  std::uint64_t q_high = n.high, q_low = n.low, r_high = 0, r_low = 0;
  for (int bit = 0; bit < 128; ++bit) {
    const bool carry = (r_high >> 63U) != 0;  // r < d < 2^128, so 2r may need a 129th bit
    r_high = (r_high << 1U) | (r_low >> 63U);
    r_low = (r_low << 1U) | (q_high >> 63U);
    q_high = (q_high << 1U) | (q_low >> 63U);
    q_low <<= 1U;
    if (carry || r_high > d.high || (r_high == d.high && r_low >= d.low)) {
      const std::uint64_t borrow = r_low < d.low ? 1U : 0U;
      r_low -= d.low;
      r_high -= d.high + borrow;
      q_low |= 1U;
    }
  }
  return {{q_low, q_high}, {r_low, r_high}};
}

}  // namespace vimu::firmware::wide::detail
