#pragma once
// Integer division by a divisor known ahead (a constant, or one fixed at configure time) as a
// multiply-high and a shift. A Cortex-M4 has no 64-bit divide: each `x / d` on int64 is a
// libgcc call of 50-100 instructions (__aeabi_ldivmod), and the per-sample path had 30 of them.
// The quotients are exactly those of `/` (tests/unit/test_divide.cpp checks them against
// it, in both 128-bit builds); x86-64 compilers do the same for constants on their own.
#include <cstdint>

#include "vimu/firmware/math/fixed_point.hpp"

namespace vimu::firmware {

// floor(x / d) for unsigned x. With s = floor(log2 d) and m = ceil(2^(64+s) / d), floor(x / d) =
// floor(m x / 2^(64+s)) for every x < 2^63 (Granlund & Montgomery 1994, theorem 4.2: it needs
// m d - 2^(64+s) <= 2^(s+1), and m d - 2^(64+s) < d < 2^(s+1)); m < 2^64 unless d is a power
// of two, which is a shift. x >= 2^63 (outside the proof) takes the divide instruction.
class UnsignedDivisor {
 public:
  constexpr UnsignedDivisor() = default;
  constexpr explicit UnsignedDivisor(std::uint64_t divisor) : divisor_(divisor == 0 ? 1 : divisor) {
    unsigned floor_log2 = 63;
    while ((divisor_ >> floor_log2) == 0) --floor_log2;
    shift_ = floor_log2;
    if ((divisor_ & (divisor_ - 1)) != 0) {
      const UInt128 power = UInt128{1} << (64U + floor_log2);
      magic_ = static_cast<std::uint64_t>((power + (divisor_ - 1)) / divisor_);
    }
  }
  constexpr std::uint64_t divisor() const { return divisor_; }

  constexpr std::uint64_t quotient(std::uint64_t x) const { return quotient_inline(x); }
  // The same as `x / d` and `x % d` on int64 (truncation toward zero, remainder with x's sign).
  // (Computed in unsigned arithmetic, so INT64_MIN / 1 is INT64_MIN as with `/`.)
  constexpr std::int64_t signed_quotient(std::int64_t x) const { return signed_quotient_inline(x); }
  constexpr std::int64_t signed_remainder(std::int64_t x) const {
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(x) - static_cast<std::uint64_t>(signed_quotient(x)) * divisor_);
  }

  // The same, always inlined: for a constexpr divisor (divide_by below) the magic number and
  // the shift then fold into the code (a call and two loads less per division).
  [[gnu::always_inline]] constexpr std::uint64_t quotient_inline(std::uint64_t x) const {
    if ((x >> 63U) != 0) [[unlikely]]
      return divide_words(x, divisor_);
    if (magic_ == 0) return x >> shift_;
    return multiply_high(x, magic_) >> shift_;
  }
  [[gnu::always_inline]] constexpr std::int64_t signed_quotient_inline(std::int64_t x) const {
    std::uint64_t magnitude = x < 0 ? 0U - static_cast<std::uint64_t>(x) : static_cast<std::uint64_t>(x);
    hide_origin(magnitude);  // else GCC corrects the magic-number product for a sign it cannot have
    const std::uint64_t q = quotient_inline(magnitude);
    return static_cast<std::int64_t>(x < 0 ? 0U - q : q);
  }

 private:
  std::uint64_t divisor_ = 1;
  std::uint64_t magic_ = 0;  // 0: a power of two
  unsigned shift_ = 0;
};

// x / kDivisor for a divisor fixed at compile time, inlined with its constants.
template <std::uint64_t kDivisor>
[[gnu::always_inline]] constexpr std::uint64_t divide_by(std::uint64_t x) {
  constexpr UnsignedDivisor kBy{kDivisor};
  return kBy.quotient_inline(x);
}
template <std::uint64_t kDivisor>
[[gnu::always_inline]] constexpr std::int64_t signed_divide_by(std::int64_t x) {
  constexpr UnsignedDivisor kBy{kDivisor};
  return kBy.signed_quotient_inline(x);
}

}  // namespace vimu::firmware
