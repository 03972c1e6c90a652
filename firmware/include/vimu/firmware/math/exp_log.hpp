#pragma once
// exp(-x) and ln(u) in integer arithmetic (128-bit intermediates), for the Gaussian
// generator's tables and rare paths and for configuration (Gauss-Markov decay factors).
// Accuracy about 1e-18 absolute in Q62, checked against long double in the tests.
#include <array>
#include <cstdint>

#include "vimu/firmware/math/fixed_point.hpp"

namespace vimu::firmware {

inline constexpr std::int64_t kLn2Q62 = 3196577161300663915;  // ln 2 * 2^62

namespace exp_detail {
// 1 / k! in Q62 for k = 0..20, built at compile time (so exp needs no division).
consteval std::array<std::int64_t, 21> make_inverse_factorials() {
  std::array<std::int64_t, 21> table{};
  Int128 value = Int128{1} << 62;
  for (std::size_t k = 0; k < table.size(); ++k) {
    if (k > 0) value /= static_cast<Int128>(k);
    table[k] = static_cast<std::int64_t>(value);
  }
  return table;
}
inline constexpr std::array<std::int64_t, 21> kInverseFactorialQ62 = make_inverse_factorials();
// 1 / ln 2 in Q62.
inline constexpr std::int64_t kInverseLn2Q61 = 3326628274461080623;  // 2^61 / ln 2
}  // namespace exp_detail

// exp(-x) for x >= 0, x and the result in Q62 (128-bit so x may exceed 2); negative x
// is treated as 0. Range reduction exp(-x) = 2^-n exp(-r), r = x - n ln 2 in [0, ln 2),
// then the Taylor series of exp(-r) to r^20 (truncation below 2^-70) by Horner's rule.
// Everything after the range checks is in 64-bit words (the values are non-negative and the
// reduced argument small), the same bits as the 128-bit formulas in the comments.
constexpr Int128 exp_negative_q62(Int128 x_q62) {
  const Int128 one = Int128{1} << 62;
  if (x_q62 <= 0) return one;
  if (x_q62 >= Int128{44} << 62) return 0;  // exp(-44) < 2^-63
  // n = floor(x / ln 2) by multiplication: ((x >> 8) * (2^61 / ln 2)) >> 115, x >> 8 < 2^60.
  const auto x_shifted = static_cast<std::uint64_t>(x_q62 >> 8);
  auto n = static_cast<std::int64_t>(multiply_high(x_shifted, static_cast<std::uint64_t>(exp_detail::kInverseLn2Q61)) >> 51U);
  // r = x - n ln 2 lies within a few ln 2 of [0, ln 2): exact modulo 2^64.
  auto r =
      static_cast<std::int64_t>(static_cast<std::uint64_t>(x_q62) - static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(kLn2Q62));
  while (r >= kLn2Q62) {
    r -= kLn2Q62;
    ++n;
  }
  while (r < 0) {
    r += kLn2Q62;
    --n;
  }
  // Every partial sum lies in [0, 1/k!] (r < 1 takes less than the next term) and r in
  // [0, ln 2): products of non-negative 64-bit values.
  const auto r64 = static_cast<std::uint64_t>(r);
  std::uint64_t sum = 0;
  for (std::size_t k = exp_detail::kInverseFactorialQ62.size(); k-- > 0;) {
    // sum = 1/k! - r * sum   (Horner for sum_k (-r)^k / k!)
    sum = static_cast<std::uint64_t>(exp_detail::kInverseFactorialQ62[k]) - multiply_shift_unsigned(sum, r64, 62);
  }
  // sum / 2^n rounded half up; sum <= 2^62, so sum + 2^(n-1) fits (n < 64 here).
  const auto shift = static_cast<unsigned>(n);
  const std::uint64_t scaled = shift == 0 ? sum : (sum + (std::uint64_t{1} << (shift - 1U))) >> shift;
  return Int128{static_cast<std::int64_t>(scaled)};
}

// exp(-dt / tau) for dt = 1 / rate: the per-step factor of a first-order decay, with
// dt / tau formed in Q62 so that long runs do not accumulate its rounding.
// dt / tau = floor(2^94 / (rate tau)) in Q62 without a general 128-bit division (whose frames
// were most of a microcontroller's stack bound): while rate tau < 2^64, long division in two
// 64-bit steps; above, the quotient is below 2^31, estimated from the divisor's top 64 bits
// (never below the true one) and corrected down by exact products.
constexpr Int128 step_over_time_constant_q62(std::uint32_t rate_hz, std::uint64_t time_constant_raw) {
  const UnsignedProduct divisor = multiply_unsigned(rate_hz, time_constant_raw);
  if (divisor.high == 0) {
    const std::uint64_t d = divisor.low, numerator_high = std::uint64_t{1} << 30;  // 2^94 = 2^30 * 2^64
    const std::uint64_t quotient_high = divide_words(numerator_high, d);
    const std::uint64_t remainder = numerator_high - quotient_high * d;
    return (static_cast<Int128>(quotient_high) << 64) | static_cast<Int128>(divide_128_by_64(remainder, 0, d));
  }
  const unsigned above = 64U - static_cast<unsigned>(std::countl_zero(divisor.high));  // 1..31 (rate tau < 2^95)
  const std::uint64_t top = (divisor.low >> above) | (divisor.high << (64U - above));
  const unsigned power = 94U - above;  // 2^94 / 2^above
  std::uint64_t quotient =
      power >= 64 ? divide_128_by_64(std::uint64_t{1} << (power - 64U), 0, top) : divide_words(std::uint64_t{1} << power, top);
  // quotient * divisor > 2^94? (quotient < 2^31 and divisor.high < 2^31: the product's high word
  // is the low product's high word plus quotient * divisor.high, below 2^63)
  auto above_power = [&](std::uint64_t q) {
    const UnsignedProduct low_part = multiply_unsigned(q, divisor.low);
    const std::uint64_t high_word = low_part.high + q * divisor.high;
    return high_word > (std::uint64_t{1} << 30) || (high_word == (std::uint64_t{1} << 30) && low_part.low != 0);
  };
  while (above_power(quotient)) --quotient;
  return static_cast<Int128>(quotient);
}

constexpr Q62 decay_per_step(std::uint32_t rate_hz, Q32 time_constant_s) {
  if (time_constant_s.raw() <= 0 || rate_hz == 0) return Q62{};
  const Int128 step_over_tau_q62 = step_over_time_constant_q62(rate_hz, static_cast<std::uint64_t>(time_constant_s.raw()));
  return Q62::from_raw(static_cast<std::int64_t>(exp_negative_q62(step_over_tau_q62)));
}

// exp(-x) for x >= 0 (Q32 in, Q62 out).
constexpr Q62 exp_negative(Q32 x) { return Q62::from_raw(static_cast<std::int64_t>(exp_negative_q62(Int128{x.raw()} << 30))); }

// ln(u / 2^64) for 0 < u (a uniform draw as a fraction of 2^64), in Q62 (<= 0). Every
// intermediate is non-negative and below 2^64, so 64-bit words give the 128-bit results.
constexpr Int128 log_of_fraction_q62(std::uint64_t u) {
  if (u == 0) return -(Int128{64} * kLn2Q62);
  // u / 2^64 = m * 2^-e with m in [1, 2).
  unsigned leading = 0;
  while (((u << leading) >> 63U) == 0) ++leading;
  const int e = static_cast<int>(leading) + 1;
  const std::uint64_t m_q62 = (u << leading) >> 1U;  // m in Q62, [2^62, 2^63)
  // ln m = 2 atanh(z), z = (m - 1) / (m + 1) in [0, 1/3).
  constexpr std::uint64_t kOne = std::uint64_t{1} << 62;
  const std::uint64_t above_one = m_q62 - kOne;  // (m - 1) << 62 as a 128-bit numerator:
  const std::uint64_t z = divide_128_by_64(above_one >> 2U, above_one << 62U, m_q62 + kOne);
  const std::uint64_t z2 = multiply_shift_unsigned(z, z, 62);
  std::uint64_t power = z;
  std::uint64_t sum = 0;
  for (std::uint32_t k = 1; k < 80 && power != 0; k += 2) {
    sum += divide_by_small(power, k);
    power = multiply_shift_unsigned(power, z2, 62);
  }
  return Int128{static_cast<std::int64_t>(2 * sum)} - Int128{e} * kLn2Q62;
}

// The same in Q32.
constexpr Q32 log_of_fraction(std::uint64_t u) { return Q32::from_raw(static_cast<std::int64_t>(round_shift(log_of_fraction_q62(u), 30))); }

}  // namespace vimu::firmware
