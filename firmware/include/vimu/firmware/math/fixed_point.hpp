#pragma once
// Q-format fixed point: Fixed<F> holds value * 2^F in an int64, so the fraction bits are
// part of the type. Rounding policy everywhere: round half up (add half an LSB, then an
// arithmetic shift right), the same as the wire reductions. Every operation that can
// overflow saturates to the int64 range instead.
#include <bit>
#include <compare>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "vimu/firmware/math/wide_integer.hpp"

namespace vimu::firmware {

// 128-bit intermediates: the compiler's own where it has one (x86-64, AArch64), else the
// portable type (32-bit cores; VIMU_PORTABLE_INT128 forces it for the x86 cross-check). The
// two give the same bits (tests/unit/test_wide_integer.cpp, and the MCU image's frames).
#if defined(__SIZEOF_INT128__) && !defined(VIMU_PORTABLE_INT128)
__extension__ typedef __int128 Int128;
__extension__ typedef unsigned __int128 UInt128;
inline constexpr bool kNativeInt128 = true;
#else
using Int128 = wide::Int128;
using UInt128 = wide::UInt128;
inline constexpr bool kNativeInt128 = false;
#endif

// A function that keeps its own stack frame: on a microcontroller (the targets without a native
// 128-bit type) the stack bound is the sum of the frames along the deepest call path, and
// inlining a function whose callees draw puts its frame on that path. On x86 the compiler
// decides (there the calls cost time and the stack does not matter).
// VIMU_INLINE_ON_PC: a small per-sample helper inlined on x86 (a call there costs more than its
// body), left to the compiler on a microcontroller (where its size counts against the flash).
// VIMU_UNROLL_AXES_ON_PC, before a loop over the three axes: unrolled on x86, where the constant
// axis makes every field's address a constant offset (the error models: 147 -> 122 ns a sample);
// a loop on a microcontroller (unrolled there it took 48 B of flash for 22 instructions).
#if defined(__SIZEOF_INT128__) && !defined(VIMU_PORTABLE_INT128)
#define VIMU_OWN_FRAME [[gnu::always_inline]] inline
#define VIMU_INLINE_ON_PC [[gnu::always_inline]] inline
#define VIMU_UNROLL_AXES_ON_PC _Pragma("GCC unroll 3")
#else
#define VIMU_OWN_FRAME [[gnu::noinline]]
#define VIMU_INLINE_ON_PC
#define VIMU_UNROLL_AXES_ON_PC
#endif

inline constexpr std::int64_t kInt64Max = std::numeric_limits<std::int64_t>::max();
inline constexpr std::int64_t kInt64Min = std::numeric_limits<std::int64_t>::min();

[[gnu::always_inline]] constexpr std::int64_t saturate64(Int128 value) {
  const auto low = static_cast<std::int64_t>(value);
  if (static_cast<Int128>(low) == value) return low;  // the common case: one compare of the high half
  return value < 0 ? kInt64Min : kInt64Max;
}

constexpr std::int64_t saturating_add(std::int64_t a, std::int64_t b) {
  std::int64_t sum = 0;
  if (__builtin_add_overflow(a, b, &sum)) return a < 0 ? kInt64Min : kInt64Max;
  return sum;
}
constexpr std::int64_t saturating_subtract(std::int64_t a, std::int64_t b) {
  std::int64_t difference = 0;
  if (__builtin_sub_overflow(a, b, &difference)) return a < 0 ? kInt64Min : kInt64Max;
  return difference;
}

// An empty asm (no instruction) that hides where a run-time value came from, on x86-64 with the
// compiler's 128-bit type: GCC emits the one-instruction widening mul/imul only when it sees two
// plain 64-bit operands; where it knows an operand's sign, or has it from a 128-bit value, it
// multiplies as mixed-sign or 128 x 128 (two or three correcting instructions more). Constants
// stay visible. The bits are the same.
template <typename T>
[[gnu::always_inline]] constexpr void hide_origin(T& value) {
  static_assert(std::is_integral_v<T>, "a register-sized integer");
#if defined(__x86_64__) && defined(__SIZEOF_INT128__) && !defined(VIMU_PORTABLE_INT128)
  if (!std::is_constant_evaluated() && !__builtin_constant_p(value)) asm("" : "+r"(value));
#else
  (void)value;
#endif
}

// The unsigned 64 x 64 -> 128 product as two halves: a few multiply instructions on a 32-bit
// core, where a general 128-bit product of sign-extended values costs several times more.
struct UnsignedProduct {
  std::uint64_t high = 0, low = 0;
};
[[gnu::always_inline]] constexpr UnsignedProduct multiply_unsigned(std::uint64_t a, std::uint64_t b) {
  if constexpr (kNativeInt128) {
    const UInt128 product = static_cast<UInt128>(a) * b;
    return {static_cast<std::uint64_t>(product >> 64), static_cast<std::uint64_t>(product)};
  } else {
    const wide::detail::Pair product = wide::detail::multiply_64x64_inline(a, b);
    return {product.high, product.low};
  }
}
[[gnu::always_inline]] constexpr std::uint64_t multiply_high(std::uint64_t a, std::uint64_t b) { return multiply_unsigned(a, b).high; }
// floor(a b / 2^shift) for 0 < shift < 64 when it fits 64 bits (the caller's range).
[[gnu::always_inline]] constexpr std::uint64_t multiply_shift_unsigned(std::uint64_t a, std::uint64_t b, unsigned shift) {
  const UnsignedProduct product = multiply_unsigned(a, b);
  return (product.high << (64U - shift)) | (product.low >> shift);
}

// The signed 64 x 64 -> 128 product, as one widening imul on x86-64 (hide_origin). Used where
// GCC got it wrong (sin_cos, world_to_body, the Gauss-Markov output); in multiply and
// multiply_units the asm cost more than it saved (GCC then inlined less), so they keep the
// plain product.
[[gnu::always_inline]] constexpr Int128 wide_product(std::int64_t a, std::int64_t b) {
  hide_origin(a);
  hide_origin(b);
  return Int128{a} * b;
}

// value / 2^shift, rounded half up. shift may be 0.
[[gnu::always_inline]] constexpr Int128 round_shift(Int128 value, unsigned shift) {
  if (shift == 0) return value;
  return (value + (Int128{1} << (shift - 1U))) >> shift;
}

template <unsigned F>
class Fixed {
  static_assert(F < 63, "fraction bits must leave a sign bit");

 public:
  static constexpr unsigned kFractionBits = F;
  static constexpr std::int64_t kOne = std::int64_t{1} << F;

  constexpr Fixed() = default;
  static constexpr Fixed from_raw(std::int64_t raw) { return Fixed(raw); }
  static constexpr Fixed from_int(std::int64_t value) { return Fixed(saturate64(Int128{value} << F)); }
  // numerator / denominator, rounded half up (denominator > 0).
  static constexpr Fixed from_ratio(std::int64_t numerator, std::int64_t denominator) {
    // floor((2 n 2^F + d) / (2 d)): round half up, also for negative ratios.
    const Int128 twice = (Int128{numerator} << (F + 1)) + denominator;
    const Int128 divisor = Int128{denominator} * 2;
    Int128 quotient = twice / divisor;
    if (twice % divisor != 0 && twice < 0) --quotient;
    return Fixed(saturate64(quotient));
  }
  static constexpr Fixed max() { return Fixed(kInt64Max); }
  static constexpr Fixed min() { return Fixed(kInt64Min); }

  constexpr std::int64_t raw() const { return raw_; }

  // Conversion to another fraction width: rounds when narrowing, saturates when widening.
  template <unsigned G>
  constexpr Fixed<G> to() const {
    if constexpr (G >= F) {
      return Fixed<G>::from_raw(saturate64(Int128{raw_} << (G - F)));
    } else {
      return Fixed<G>::from_raw(saturate64(round_shift(raw_, F - G)));
    }
  }

  friend constexpr Fixed operator+(Fixed a, Fixed b) { return Fixed(saturating_add(a.raw_, b.raw_)); }
  friend constexpr Fixed operator-(Fixed a, Fixed b) { return Fixed(saturating_subtract(a.raw_, b.raw_)); }
  friend constexpr Fixed operator-(Fixed a) { return Fixed(saturate64(-Int128{a.raw_})); }
  constexpr Fixed& operator+=(Fixed other) { return *this = *this + other; }
  constexpr Fixed& operator-=(Fixed other) { return *this = *this - other; }
  friend constexpr bool operator==(Fixed, Fixed) = default;
  friend constexpr auto operator<=>(Fixed a, Fixed b) { return a.raw_ <=> b.raw_; }

  // Scaling by an integer (saturating).
  friend constexpr Fixed operator*(Fixed a, std::int64_t k) { return Fixed(saturate64(Int128{a.raw_} * k)); }

 private:
  constexpr explicit Fixed(std::int64_t raw) : raw_(raw) {}
  std::int64_t raw_ = 0;
};

// a * b with the result in Fixed<R>: exact 128-bit product, one rounding, saturation.
template <unsigned R, unsigned A, unsigned B>
constexpr Fixed<R> multiply(Fixed<A> a, Fixed<B> b) {
  static_assert(A + B >= R, "multiply would need a left shift");
  const Int128 product = Int128{a.raw()} * b.raw();
  return Fixed<R>::from_raw(saturate64(round_shift(product, A + B - R)));
}

// a * b in Q62 for two unit-range values (sines, cosines, rotation entries: |a|, |b| < 1.25, as
// sin_cos's outputs are): |a b| < 1.57, so the rounded product always fits and, unlike
// multiply<62>, needs no saturation test. The same bits as multiply<62> for such values.
constexpr Fixed<62> multiply_units(Fixed<62> a, Fixed<62> b) {
  return Fixed<62>::from_raw(static_cast<std::int64_t>(round_shift(Int128{a.raw()} * b.raw(), 62)));
}

// Physical quantities inside the firmware: SI units in Q32.32 (range +-2^31, resolution
// 2.3e-10); unit-range values (sin, cos, rotation entries) in Q2.62... stored as Q62.
using Q32 = Fixed<32>;
using Q62 = Fixed<62>;
using Q30 = Fixed<30>;

// floor((high 2^64 + low) / divisor) for high < divisor (so the quotient fits 64 bits), by
// restoring division one bit at a time, in 64-bit words only (on a 32-bit core a general
// 128-bit division's frames were 400 bytes of stack).
constexpr std::uint64_t divide_128_by_64_bitwise(std::uint64_t high, std::uint64_t low, std::uint64_t divisor) {
  std::uint64_t quotient = 0;
  for (int bit = 0; bit < 64; ++bit) {
    const bool carry = (high >> 63U) != 0;
    high = (high << 1U) | (low >> 63U);
    low <<= 1U;
    quotient <<= 1U;
    if (carry || high >= divisor) {
      high -= divisor;
      quotient |= 1U;
    }
  }
  return quotient;
}
// The same quotient; where the 128-bit type is native, by its division (the Gaussian tail's two
// divisions took most of that rare path's time bit by bit).
constexpr std::uint64_t divide_128_by_64(std::uint64_t high, std::uint64_t low, std::uint64_t divisor) {
  if constexpr (kNativeInt128) {
    if (high < divisor) return static_cast<std::uint64_t>(((static_cast<UInt128>(high) << 64U) | low) / divisor);
  }
  return divide_128_by_64_bitwise(high, low, divisor);
}

// n / d (d != 0) in 64-bit words. A Cortex-M has no 64-bit divide, and libgcc's (__udivmoddi4,
// 0.9 KB with its entry points) was most of the image's library code for a few divisions in
// configuration and rare paths: without a native __int128 these take the restoring division
// above (64 steps). Where __int128 is native, the divide instruction.
constexpr std::uint64_t divide_words(std::uint64_t n, std::uint64_t d) {
  if constexpr (kNativeInt128) {
    return n / d;
  } else {
    return divide_128_by_64(0, n, d);
  }
}
// n / d for 0 < d < 2^16, in four 32-bit divisions of 16-bit digits (each partial remainder is
// below d, so it and the next digit fit 32 bits): a Cortex-M's UDIV, no library call.
constexpr std::uint64_t divide_by_small(std::uint64_t n, std::uint32_t d) {
  if constexpr (kNativeInt128) {
    return n / d;
  } else {
    std::uint64_t quotient = 0;
    std::uint32_t remainder = 0;
    for (int shift = 48; shift >= 0; shift -= 16) {
      const std::uint32_t part = (remainder << 16U) | static_cast<std::uint32_t>((n >> shift) & 0xFFFFU);
      quotient = (quotient << 16U) | (part / d);
      remainder = part % d;
    }
    return quotient;
  }
}

// floor(sqrt(value)) for 0 < value < 2^126, given as its halves: Newton's iteration from
// above, where each value / x fits 64 bits, so it is one 128 / 64 division in words.
constexpr std::uint64_t isqrt_below_2_126(std::uint64_t high, std::uint64_t low) {
  const unsigned bits =
      high != 0 ? 128U - static_cast<unsigned>(std::countl_zero(high)) : 64U - static_cast<unsigned>(std::countl_zero(low));
  std::uint64_t x = std::uint64_t{1} << ((bits + 1) / 2);  // >= sqrt(value), <= 2^63, so high < x
  for (;;) {
    const std::uint64_t q = divide_128_by_64(high, low, x);
    const std::uint64_t y = (x >> 1U) + (q >> 1U) + (x & q & 1U);  // floor((x + q) / 2)
    if (y >= x) break;
    x = y;
  }
  return x;
}

// Integer square root: floor(sqrt(value)). Above 2^126: t = floor(sqrt(value / 4)), and the
// root is 2t or 2t + 1. Any correct method gives the same floor.
constexpr std::uint64_t isqrt(UInt128 value) {
  if (value == 0) return 0;
  if (value < (UInt128{1} << 126)) return isqrt_below_2_126(static_cast<std::uint64_t>(value >> 64), static_cast<std::uint64_t>(value));
  const UInt128 quarter = value >> 2;
  const std::uint64_t twice = isqrt_below_2_126(static_cast<std::uint64_t>(quarter >> 64), static_cast<std::uint64_t>(quarter)) << 1U;
  const UInt128 next = static_cast<UInt128>(twice + 1U);
  return next * next <= value ? twice + 1U : twice;
}

// sqrt of a non-negative Fixed<F>, result in Fixed<F> (floor).
template <unsigned F>
constexpr Fixed<F> sqrt(Fixed<F> value) {
  if (value.raw() <= 0) return Fixed<F>{};
  return Fixed<F>::from_raw(static_cast<std::int64_t>(isqrt(static_cast<UInt128>(value.raw()) << F)));
}

}  // namespace vimu::firmware
