#pragma once
// sin/cos in integer arithmetic. Angles are binary angles (a uint32 fraction of a turn,
// resolution 1.46e-9 rad), so wrapping is free. Method: a 256-entry sine table in Q62
// (computed at compile time by an integer Taylor series) and angle addition with the
// remainder delta < 2 pi / 256: sin(a + d) = sin a cos d + cos a sin d, where cos d and
// sin d use their Taylor series to d^4 and d^5 (truncation error < 3e-13). Documented and
// tested maximum error against long double: 2e-12 (tests/unit/test_firmware_math.cpp).
#include <array>
#include <cstdint>

#include "vimu/firmware/math/divide.hpp"
#include "vimu/firmware/math/fixed_point.hpp"

namespace vimu::firmware {

struct BinaryAngle {
  std::uint32_t turns_q32 = 0;  // angle / (2 pi) * 2^32, modulo 2^32
};

// Constants, rounded to nearest (checked against long double in the tests).
inline constexpr std::int64_t kPiQ60 = 3622009729038561421;                // pi * 2^60
inline constexpr std::int64_t kTwoPiQ30 = 6746518852;                      // 2 pi * 2^30
inline constexpr std::uint64_t kInverseTwoPiQ64 = 2935890503282001226ULL;  // 2^64 / (2 pi)
inline constexpr std::int64_t kDegreeQ62 = 80489105089745809;              // pi / 180 * 2^62

namespace trig_detail {
// sin(x) for 0 <= x <= pi/2 given in Q60, by Taylor series in 128-bit Q60.
consteval Int128 sin_first_quadrant_q60(Int128 x) {
  const Int128 x2 = (x * x) >> 60;
  Int128 term = x;
  Int128 sum = x;
  for (int n = 1; n < 20; ++n) {
    term = -(term * x2 >> 60) / ((2 * n) * (2 * n + 1));
    sum += term;
  }
  return sum;
}
// sin(j pi / 128) for j = 0..64 in Q62: the first quadrant, from which the others follow.
consteval std::array<std::int64_t, 65> make_quarter_sine_q62() {
  std::array<std::int64_t, 65> quarter{};
  for (int j = 0; j <= 64; ++j) {
    const Int128 x = (Int128{kPiQ60} * j + 64) / 128;  // j * (pi/2) / 64
    quarter[static_cast<std::size_t>(j)] = static_cast<std::int64_t>(sin_first_quadrant_q60(x) << 2);
  }
  quarter[64] = std::int64_t{1} << 62;
  return quarter;
}
inline constexpr std::array<std::int64_t, 65> kQuarterSineQ62 = make_quarter_sine_q62();
// sin(i 2 pi / 256) from the quarter by symmetry.
constexpr std::int64_t sine_from_quarter(std::uint32_t i) {
  const std::uint32_t quadrant = (i >> 6U) & 3U, j = i & 63U;
  const std::int64_t value = kQuarterSineQ62[(quadrant & 1U) == 0 ? j : 64U - j];
  return quadrant < 2 ? value : -value;
}
// Where the 2 KB of the whole table do not fit the flash (a microcontroller: the targets without
// a native 128-bit type) sin_cos looks up the quarter; the same values either way.
inline constexpr bool kQuarterSineTable = !kNativeInt128;
consteval std::array<std::int64_t, kQuarterSineTable ? 0 : 256> make_sine_table_q62() {
  std::array<std::int64_t, kQuarterSineTable ? 0 : 256> table{};
  for (std::uint32_t i = 0; i < table.size(); ++i) table[i] = sine_from_quarter(i);
  return table;
}
inline constexpr auto kSineQ62 = make_sine_table_q62();
constexpr std::int64_t sine_entry(std::uint32_t i) {
  if constexpr (kQuarterSineTable) {
    return sine_from_quarter(i);
  } else {
    return kSineQ62[i & 0xFFU];
  }
}
}  // namespace trig_detail

struct SinCos {
  Q62 sin;
  Q62 cos;
};

constexpr SinCos sin_cos(BinaryAngle angle) {
  const std::uint32_t index = angle.turns_q32 >> 24U;
  const std::int64_t rest = angle.turns_q32 & 0xFFFFFFU;
  // The remainder d in rad, Q62 (0 <= d < 2^57), and its powers: non-negative, so unsigned
  // products and quotients give the bits of the signed 128-bit ones.
  const auto d = static_cast<std::uint64_t>(rest * kTwoPiQ30);
  const std::uint64_t d2 = multiply_shift_unsigned(d, d, 62);
  const std::uint64_t d3 = multiply_shift_unsigned(d2, d, 62);
  const std::uint64_t d4 = multiply_shift_unsigned(d2, d2, 62);
  const std::uint64_t d5 = multiply_shift_unsigned(d4, d, 62);
  const auto cos_d = static_cast<std::int64_t>((std::uint64_t{1} << 62) - d2 / 2 + divide_by<24>(d4));
  const auto sin_d = static_cast<std::int64_t>(d - divide_by<6>(d3) + divide_by<120>(d5));
  const std::int64_t s = trig_detail::sine_entry(index);
  const std::int64_t c = trig_detail::sine_entry(index + 64U);
  const Int128 sin_sum = wide_product(s, cos_d) + wide_product(c, sin_d);
  const Int128 cos_sum = wide_product(c, cos_d) - wide_product(s, sin_d);
  // |s|, |c| <= 2^62, 0 < cos_d <= 2^62 and 0 <= sin_d < 2^57: each sum is below 2^124 + 2^119, so
  // the results are below 2^62 + 2^57 (unit range, no saturation needed).
  return {Q62::from_raw(static_cast<std::int64_t>(round_shift(sin_sum, 62))),
          Q62::from_raw(static_cast<std::int64_t>(round_shift(cos_sum, 62)))};
}

// Radians (Q32) to a binary angle: multiply by 1 / (2 pi) and keep the fraction of a turn.
constexpr BinaryAngle angle_from_radians(Q32 radians) {
  const Int128 turns_q96 = Int128{radians.raw()} * static_cast<Int128>(kInverseTwoPiQ64);
  return {static_cast<std::uint32_t>(static_cast<std::uint64_t>(round_shift(turns_q96, 64)))};
}

}  // namespace vimu::firmware
