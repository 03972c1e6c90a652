#pragma once
// 128-bit integers for cores without a native one (every 32-bit GCC target: no __int128).
// wide::Int128 and wide::UInt128 behave as GCC's __int128 and unsigned __int128 do: two's
// complement, products and sums modulo 2^128, division truncating toward zero with the
// remainder taking the dividend's sign, >> arithmetic on the signed type, static_cast to a
// narrower integer keeping the low bits. Everything is constexpr, so the compile-time tables
// (trig, the Gaussian ziggurat) come out the same. Built from 32 x 32 -> 64 products and 64-bit
// additions only; division takes the 64-bit path whenever both operands fit (all per-sample
// divisions do). tests/unit/test_wide_integer.cpp checks every operation against __int128.
#include <bit>
#include <compare>
#include <concepts>
#include <cstdint>
#include <type_traits>

namespace vimu::firmware::wide {

namespace detail {

struct Pair {  // two's-complement 128 bits
  std::uint64_t low = 0, high = 0;
};

[[gnu::always_inline]] constexpr Pair multiply_64x64_inline(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t a0 = a & 0xFFFFFFFFU, a1 = a >> 32, b0 = b & 0xFFFFFFFFU, b1 = b >> 32;
  const std::uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
  const std::uint64_t middle = (p00 >> 32) + (p01 & 0xFFFFFFFFU) + (p10 & 0xFFFFFFFFU);
  return {(middle << 32) | (p00 & 0xFFFFFFFFU), p11 + (p01 >> 32) + (p10 >> 32) + (middle >> 32)};
}
constexpr Pair multiply_inline(Pair a, Pair b) {  // the low 128 bits of the product
  Pair p = multiply_64x64_inline(a.low, b.low);
  p.high += a.low * b.high + a.high * b.low;
  return p;
}
[[gnu::always_inline]] constexpr Pair add(Pair a, Pair b) {
  const std::uint64_t low = a.low + b.low;
  return {low, a.high + b.high + (low < a.low ? 1U : 0U)};
}
[[gnu::always_inline]] constexpr Pair negate(Pair a) { return add({~a.low, ~a.high}, {1, 0}); }
constexpr Pair subtract(Pair a, Pair b) { return add(a, negate(b)); }
[[gnu::always_inline]] constexpr Pair shift_left(Pair a, unsigned shift) {
  if (shift == 0) return a;
  if (shift >= 64) return {0, a.low << (shift - 64)};
  return {a.low << shift, (a.high << shift) | (a.low >> (64 - shift))};
}
[[gnu::always_inline]] constexpr Pair shift_right_logical(Pair a, unsigned shift) {
  if (shift == 0) return a;
  if (shift >= 64) return {a.high >> (shift - 64), 0};
  return {(a.low >> shift) | (a.high << (64 - shift)), a.high >> shift};
}
[[gnu::always_inline]] constexpr Pair shift_right_arithmetic(Pair a, unsigned shift) {
  const std::uint64_t fill = (a.high >> 63) != 0 ? ~std::uint64_t{0} : 0;
  if (shift == 0) return a;
  if (shift >= 64) {
    const unsigned rest = shift - 64;
    return {rest == 0 ? a.high : (a.high >> rest) | (fill << (64 - rest)), fill};
  }
  return {(a.low >> shift) | (a.high << (64 - shift)), (a.high >> shift) | (fill << (64 - shift))};
}
constexpr bool less_unsigned(Pair a, Pair b) { return a.high != b.high ? a.high < b.high : a.low < b.low; }
constexpr unsigned leading_zeros(Pair a) {
  return a.high != 0 ? static_cast<unsigned>(std::countl_zero(a.high)) : 64U + static_cast<unsigned>(std::countl_zero(a.low));
}

struct Division {
  Pair quotient, remainder;
};
// Unsigned n / d (d != 0; by zero: quotient 0, remainder n).
constexpr Division divide_unsigned_inline(Pair n, Pair d) {
  if (d.high == 0 && d.low == 0) return {{}, n};
  if (n.high == 0 && d.high == 0) return {{n.low / d.low, 0}, {n.low % d.low, 0}};
  if (less_unsigned(n, d)) return {{}, n};
  if (d.high == 0 && d.low <= 0xFFFFFFFFU) {
    // Four 32-bit digits, each a 64 / 32 division.
    const std::uint64_t digits[4] = {n.high >> 32, n.high & 0xFFFFFFFFU, n.low >> 32, n.low & 0xFFFFFFFFU};
    std::uint64_t quotient_digits[4] = {}, remainder = 0;
    for (int i = 0; i < 4; ++i) {
      const std::uint64_t part = (remainder << 32) | digits[i];
      quotient_digits[i] = part / d.low;
      remainder = part % d.low;
    }
    return {{(quotient_digits[2] << 32) | quotient_digits[3], (quotient_digits[0] << 32) | quotient_digits[1]}, {remainder, 0}};
  }
  // Shift and subtract, one quotient bit per step from the top bit d can be shifted to.
  const unsigned steps = leading_zeros(d) - leading_zeros(n);
  Pair divisor = shift_left(d, steps), quotient{}, remainder = n;
  for (unsigned i = 0; i <= steps; ++i) {
    quotient = shift_left(quotient, 1);
    if (!less_unsigned(remainder, divisor)) {
      remainder = subtract(remainder, divisor);
      quotient.low |= 1U;
    }
    divisor = shift_right_logical(divisor, 1);
  }
  return {quotient, remainder};
}

// The rare, large cases (a product of two full 128-bit values, a division) are one out-of-line
// copy each at run time (wide_integer.cpp); everything else is inlined. Compile-time evaluation
// uses the same code.
Pair multiply_runtime(Pair a, Pair b);
Division divide_unsigned_runtime(Pair n, Pair d);

constexpr bool fits_64(Pair a) { return a.high == (static_cast<std::int64_t>(a.low) < 0 ? ~std::uint64_t{0} : 0); }
// Both factors sign-extended 64-bit values (nearly every product in the firmware): the unsigned
// 64 x 64 product, corrected for the signs (a negative a is a.low - 2^64).
[[gnu::always_inline]] constexpr Pair multiply_signed_64x64(std::uint64_t a, std::uint64_t b) {
  Pair p = multiply_64x64_inline(a, b);
  if (static_cast<std::int64_t>(a) < 0) p.high -= b;
  if (static_cast<std::int64_t>(b) < 0) p.high -= a;
  return p;
}
[[gnu::always_inline]] constexpr Pair multiply(Pair a, Pair b) {
  if (std::is_constant_evaluated()) return multiply_inline(a, b);
  if (fits_64(a) && fits_64(b)) return multiply_signed_64x64(a.low, b.low);
  return multiply_runtime(a, b);
}
constexpr Division divide_unsigned(Pair n, Pair d) {
  if (std::is_constant_evaluated()) return divide_unsigned_inline(n, d);
  return divide_unsigned_runtime(n, d);
}

template <typename T>
constexpr Pair from_integral(T value) {
  if constexpr (std::signed_integral<T>) {
    const auto wide_value = static_cast<std::int64_t>(value);
    return {static_cast<std::uint64_t>(wide_value), wide_value < 0 ? ~std::uint64_t{0} : 0};
  } else {
    return {static_cast<std::uint64_t>(value), 0};
  }
}

}  // namespace detail

class UInt128;

class Int128 {
 public:
  constexpr Int128() = default;
  template <std::integral T>
  [[gnu::always_inline]] constexpr Int128(T value) : bits_(detail::from_integral(value)) {}  // NOLINT: as the built-in type converts
  constexpr explicit Int128(UInt128 value);
  static constexpr Int128 from_halves(std::uint64_t high, std::uint64_t low) { return Int128(detail::Pair{low, high}); }

  template <std::integral T>
  constexpr explicit operator T() const {
    return static_cast<T>(bits_.low);  // the low bits, as a narrowing cast of __int128
  }
  constexpr explicit operator bool() const { return (bits_.low | bits_.high) != 0; }
  constexpr std::uint64_t low() const { return bits_.low; }
  constexpr std::uint64_t high() const { return bits_.high; }

  [[gnu::always_inline]] friend constexpr Int128 operator+(Int128 a, Int128 b) { return Int128(detail::add(a.bits_, b.bits_)); }
  [[gnu::always_inline]] friend constexpr Int128 operator-(Int128 a, Int128 b) { return Int128(detail::subtract(a.bits_, b.bits_)); }
  [[gnu::always_inline]] friend constexpr Int128 operator*(Int128 a, Int128 b) { return Int128(detail::multiply(a.bits_, b.bits_)); }
  [[gnu::always_inline]] friend constexpr Int128 operator/(Int128 a, Int128 b) { return Int128(divide(a, b).quotient); }
  [[gnu::always_inline]] friend constexpr Int128 operator%(Int128 a, Int128 b) { return Int128(divide(a, b).remainder); }
  [[gnu::always_inline]] friend constexpr Int128 operator-(Int128 a) { return Int128(detail::negate(a.bits_)); }
  [[gnu::always_inline]] friend constexpr Int128 operator+(Int128 a) { return a; }
  [[gnu::always_inline]] friend constexpr Int128 operator~(Int128 a) { return Int128(detail::Pair{~a.bits_.low, ~a.bits_.high}); }
  [[gnu::always_inline]] friend constexpr Int128 operator&(Int128 a, Int128 b) {
    return Int128(detail::Pair{a.bits_.low & b.bits_.low, a.bits_.high & b.bits_.high});
  }
  [[gnu::always_inline]] friend constexpr Int128 operator|(Int128 a, Int128 b) {
    return Int128(detail::Pair{a.bits_.low | b.bits_.low, a.bits_.high | b.bits_.high});
  }
  template <std::integral S>
  [[gnu::always_inline]] friend constexpr Int128 operator<<(Int128 a, S shift) {
    return Int128(detail::shift_left(a.bits_, static_cast<unsigned>(shift)));
  }
  template <std::integral S>
  [[gnu::always_inline]] friend constexpr Int128 operator>>(Int128 a, S shift) {
    return Int128(detail::shift_right_arithmetic(a.bits_, static_cast<unsigned>(shift)));
  }
  [[gnu::always_inline]] friend constexpr bool operator==(Int128 a, Int128 b) {
    return a.bits_.low == b.bits_.low && a.bits_.high == b.bits_.high;
  }
  [[gnu::always_inline]] friend constexpr std::strong_ordering operator<=>(Int128 a, Int128 b) {
    const auto ha = static_cast<std::int64_t>(a.bits_.high), hb = static_cast<std::int64_t>(b.bits_.high);
    if (ha != hb) return ha <=> hb;
    return a.bits_.low <=> b.bits_.low;
  }

  [[gnu::always_inline]] constexpr Int128& operator+=(Int128 b) { return *this = *this + b; }
  [[gnu::always_inline]] constexpr Int128& operator-=(Int128 b) { return *this = *this - b; }
  constexpr Int128& operator*=(Int128 b) { return *this = *this * b; }
  constexpr Int128& operator/=(Int128 b) { return *this = *this / b; }
  constexpr Int128& operator%=(Int128 b) { return *this = *this % b; }
  template <std::integral S>
  constexpr Int128& operator<<=(S shift) {
    return *this = *this << shift;
  }
  template <std::integral S>
  constexpr Int128& operator>>=(S shift) {
    return *this = *this >> shift;
  }
  constexpr Int128& operator++() { return *this += 1; }
  constexpr Int128& operator--() { return *this -= 1; }

 private:
  friend class UInt128;
  constexpr explicit Int128(detail::Pair bits) : bits_(bits) {}
  constexpr bool negative() const { return (bits_.high >> 63) != 0; }
  static constexpr detail::Division divide(Int128 a, Int128 b) {
    // (Operands that fit 64 bits take divide_unsigned's one-word case: no library call.)
    const detail::Pair n = a.negative() ? detail::negate(a.bits_) : a.bits_;
    const detail::Pair d = b.negative() ? detail::negate(b.bits_) : b.bits_;
    const detail::Division u = detail::divide_unsigned(n, d);
    return {a.negative() != b.negative() ? detail::negate(u.quotient) : u.quotient,
            a.negative() ? detail::negate(u.remainder) : u.remainder};
  }
  detail::Pair bits_{};
};

class UInt128 {
 public:
  constexpr UInt128() = default;
  template <std::integral T>
  constexpr UInt128(T value) : bits_(detail::from_integral(value)) {}  // NOLINT: as the built-in type converts
  constexpr explicit UInt128(Int128 value) : bits_(value.bits_) {}
  static constexpr UInt128 from_halves(std::uint64_t high, std::uint64_t low) { return UInt128(detail::Pair{low, high}); }

  template <std::integral T>
  constexpr explicit operator T() const {
    return static_cast<T>(bits_.low);
  }
  constexpr explicit operator bool() const { return (bits_.low | bits_.high) != 0; }
  constexpr std::uint64_t low() const { return bits_.low; }
  constexpr std::uint64_t high() const { return bits_.high; }

  friend constexpr UInt128 operator+(UInt128 a, UInt128 b) { return UInt128(detail::add(a.bits_, b.bits_)); }
  friend constexpr UInt128 operator-(UInt128 a, UInt128 b) { return UInt128(detail::subtract(a.bits_, b.bits_)); }
  friend constexpr UInt128 operator*(UInt128 a, UInt128 b) { return UInt128(detail::multiply(a.bits_, b.bits_)); }
  friend constexpr UInt128 operator/(UInt128 a, UInt128 b) { return UInt128(detail::divide_unsigned(a.bits_, b.bits_).quotient); }
  friend constexpr UInt128 operator%(UInt128 a, UInt128 b) { return UInt128(detail::divide_unsigned(a.bits_, b.bits_).remainder); }
  friend constexpr UInt128 operator~(UInt128 a) { return UInt128(detail::Pair{~a.bits_.low, ~a.bits_.high}); }
  friend constexpr UInt128 operator&(UInt128 a, UInt128 b) {
    return UInt128(detail::Pair{a.bits_.low & b.bits_.low, a.bits_.high & b.bits_.high});
  }
  friend constexpr UInt128 operator|(UInt128 a, UInt128 b) {
    return UInt128(detail::Pair{a.bits_.low | b.bits_.low, a.bits_.high | b.bits_.high});
  }
  template <std::integral S>
  friend constexpr UInt128 operator<<(UInt128 a, S shift) {
    return UInt128(detail::shift_left(a.bits_, static_cast<unsigned>(shift)));
  }
  template <std::integral S>
  friend constexpr UInt128 operator>>(UInt128 a, S shift) {
    return UInt128(detail::shift_right_logical(a.bits_, static_cast<unsigned>(shift)));
  }
  friend constexpr bool operator==(UInt128 a, UInt128 b) { return a.bits_.low == b.bits_.low && a.bits_.high == b.bits_.high; }
  friend constexpr std::strong_ordering operator<=>(UInt128 a, UInt128 b) {
    if (a.bits_.high != b.bits_.high) return a.bits_.high <=> b.bits_.high;
    return a.bits_.low <=> b.bits_.low;
  }

  constexpr UInt128& operator+=(UInt128 b) { return *this = *this + b; }
  constexpr UInt128& operator-=(UInt128 b) { return *this = *this - b; }
  constexpr UInt128& operator*=(UInt128 b) { return *this = *this * b; }
  constexpr UInt128& operator/=(UInt128 b) { return *this = *this / b; }
  template <std::integral S>
  constexpr UInt128& operator<<=(S shift) {
    return *this = *this << shift;
  }
  template <std::integral S>
  constexpr UInt128& operator>>=(S shift) {
    return *this = *this >> shift;
  }

 private:
  friend class Int128;
  constexpr explicit UInt128(detail::Pair bits) : bits_(bits) {}
  detail::Pair bits_{};
};

constexpr Int128::Int128(UInt128 value) : bits_(value.bits_) {}

}  // namespace vimu::firmware::wide
