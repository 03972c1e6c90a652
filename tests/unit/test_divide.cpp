// UnsignedDivisor (firmware/math/divide.hpp) against the `/` and `%` operators, for the divisors
// the firmware uses and random ones, at the edges of the proven range and beyond it. Built into
// both the native test program and vimu_portable_tests (the Cortex-M arithmetic on x86).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "vimu/firmware/math/divide.hpp"
#include "vimu/firmware/math/exp_log.hpp"

namespace {

using vimu::firmware::UnsignedDivisor;

std::uint64_t splitmix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

std::vector<std::uint64_t> divisors_to_check() {
  std::vector<std::uint64_t> divisors = {1, 2, 3, 4, 5, 6, 7, 24, 120, 20, 40, 100, 200, 1000, 65535, 1000000000};
  for (unsigned k = 1; k < 64; ++k) {
    const std::uint64_t power = std::uint64_t{1} << k;
    divisors.insert(divisors.end(), {power - 1, power, power + 1});
  }
  std::uint64_t state = 7;
  for (int i = 0; i < 300; ++i) divisors.push_back((splitmix(state) >> (splitmix(state) % 64U)) | 1U);
  return divisors;
}

std::vector<std::uint64_t> dividends_for(std::uint64_t d, std::uint64_t& state) {
  std::vector<std::uint64_t> x = {0,
                                  1,
                                  d - 1,
                                  d,
                                  d + 1,
                                  2 * d - 1,
                                  2 * d,
                                  (std::uint64_t{1} << 62) - 1,
                                  (std::uint64_t{1} << 63) - 1,
                                  std::uint64_t{1} << 63,
                                  ~std::uint64_t{0}};
  // Just below and at multiples of d near the top of the range (where a wrong magic shows).
  const std::uint64_t top = ((std::uint64_t{1} << 63) - 1) / d * d;
  x.insert(x.end(), {top, top - 1, top - d, top - d + 1});
  for (int i = 0; i < 200; ++i) x.push_back(splitmix(state) >> (splitmix(state) % 64U));
  return x;
}

TEST(Divide, UnsignedQuotientsAreThoseOfTheDivideOperator) {
  std::uint64_t state = 1;
  for (const std::uint64_t d : divisors_to_check()) {
    const UnsignedDivisor by(d);
    ASSERT_EQ(by.divisor(), d);
    for (const std::uint64_t x : dividends_for(d, state)) ASSERT_EQ(by.quotient(x), x / d) << x << " / " << d;
  }
}

// The word divisions that replace the C library's 64-bit divide on a microcontroller (in the
// portable build: the restoring division and the 16-bit-digit one).
TEST(Divide, WordDivisionsAreThoseOfTheDivideOperator) {
  std::uint64_t state = 9;
  for (const std::uint64_t d : divisors_to_check()) {
    for (const std::uint64_t x : dividends_for(d, state)) {
      ASSERT_EQ(vimu::firmware::divide_words(x, d), x / d) << x << " / " << d;
      if (d < 65536U) {
        ASSERT_EQ(vimu::firmware::divide_by_small(x, static_cast<std::uint32_t>(d)), x / d) << x << " / " << d;
      }
    }
  }
  static_assert(vimu::firmware::divide_words(~std::uint64_t{0}, 3) == ~std::uint64_t{0} / 3);
  static_assert(vimu::firmware::divide_by_small(~std::uint64_t{0}, 65535) == ~std::uint64_t{0} / 65535);
}

TEST(Divide, SignedQuotientsAndRemaindersAreThoseOfTheOperators) {
  std::uint64_t state = 2;
  for (const std::uint64_t d : divisors_to_check()) {
    if (d > static_cast<std::uint64_t>(INT64_MAX)) continue;
    const UnsignedDivisor by(d);
    const auto sd = static_cast<std::int64_t>(d);
    for (const std::uint64_t u : dividends_for(d, state)) {
      for (const std::int64_t x : {static_cast<std::int64_t>(u), -static_cast<std::int64_t>(u >> 1U), INT64_MIN, INT64_MAX}) {
        if (x == INT64_MIN && sd == -1) continue;
        ASSERT_EQ(by.signed_quotient(x), x / sd) << x << " / " << d;
        ASSERT_EQ(by.signed_remainder(x), x % sd) << x << " % " << d;
      }
    }
  }
}

TEST(Divide, WorksAtCompileTime) {
  constexpr UnsignedDivisor kBy1e9{1000000000};
  static_assert(kBy1e9.signed_quotient(-2999999999) == -2);
  static_assert(kBy1e9.signed_remainder(-2999999999) == -999999999);
  static_assert(UnsignedDivisor{24}.quotient(std::uint64_t{1} << 62) == (std::uint64_t{1} << 62) / 24);
  EXPECT_EQ(UnsignedDivisor{0}.divisor(), 1U);  // a zero divisor becomes 1 rather than undefined
}

}  // namespace

// log_of_fraction_q62 in 64-bit words against the 128-bit formula it replaced (kept here as the
// reference, written with __int128: x86 has it, whatever the firmware's type), and the
// restoring division it uses against __int128's.
namespace {

__extension__ typedef __int128 Native128;
__extension__ typedef unsigned __int128 NativeU128;

Native128 log_of_fraction_q62_128(std::uint64_t u) {
  const Native128 ln2 = vimu::firmware::kLn2Q62;
  if (u == 0) return -(Native128{64} * ln2);
  unsigned leading = 0;
  while (((u << leading) >> 63U) == 0) ++leading;
  const int e = static_cast<int>(leading) + 1;
  const NativeU128 m_q62 = static_cast<NativeU128>(u << leading) >> 1;
  const Native128 one = Native128{1} << 62;
  const Native128 z = ((static_cast<Native128>(m_q62) - one) << 62) / (static_cast<Native128>(m_q62) + one);
  const Native128 z2 = (z * z) >> 62;
  Native128 power = z, sum = 0;
  for (int k = 1; k < 80 && power != 0; k += 2) {
    sum += power / k;
    power = (power * z2) >> 62;
  }
  return 2 * sum - Native128{e} * ln2;
}

TEST(Divide, TheLogOfAFractionIsTheOneIn128BitArithmetic) {
  std::uint64_t state = 3;
  std::vector<std::uint64_t> inputs = {
      0, 1, 2, 3, ~std::uint64_t{0}, std::uint64_t{1} << 63, (std::uint64_t{1} << 63) - 1, (std::uint64_t{1} << 63) + 1};
  for (unsigned k = 0; k < 64; ++k) inputs.insert(inputs.end(), {std::uint64_t{1} << k, (std::uint64_t{1} << k) | 1U});
  for (int i = 0; i < 20000; ++i) inputs.push_back(splitmix(state) >> (splitmix(state) % 64U));
  for (const std::uint64_t u : inputs) {
    const auto value = vimu::firmware::log_of_fraction_q62(u);
    const Native128 expected = log_of_fraction_q62_128(u);
    ASSERT_EQ(static_cast<std::uint64_t>(value), static_cast<std::uint64_t>(expected)) << u;
    ASSERT_EQ(static_cast<std::int64_t>(value >> 64), static_cast<std::int64_t>(expected >> 64)) << u;
  }
}

TEST(Divide, TheRestoringDivisionIsTheOneOf128BitIntegers) {
  std::uint64_t state = 4;
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t divisor = splitmix(state) | (i % 2 == 0 ? std::uint64_t{1} << 63 : 1U);
    const std::uint64_t high = splitmix(state) % divisor, low = splitmix(state);
    const NativeU128 expected = ((static_cast<NativeU128>(high) << 64) | low) / divisor;
    ASSERT_EQ(vimu::firmware::divide_128_by_64_bitwise(high, low, divisor), static_cast<std::uint64_t>(expected));
    ASSERT_EQ(vimu::firmware::divide_128_by_64(high, low, divisor), static_cast<std::uint64_t>(expected));
  }
}

}  // namespace

// exp(-x) in 64-bit words against the 128-bit formula it replaced.
namespace {

Native128 exp_negative_q62_128(Native128 x_q62) {
  const Native128 one = Native128{1} << 62;
  const Native128 ln2 = vimu::firmware::kLn2Q62;
  if (x_q62 <= 0) return one;
  if (x_q62 >= Native128{44} << 62) return 0;
  Native128 n = (x_q62 >> 8) * vimu::firmware::exp_detail::kInverseLn2Q61 >> (61 + 54);
  Native128 r = x_q62 - n * ln2;
  while (r >= ln2) r -= ln2, ++n;
  while (r < 0) r += ln2, --n;
  Native128 sum = 0;
  for (std::size_t k = vimu::firmware::exp_detail::kInverseFactorialQ62.size(); k-- > 0;) {
    sum = Native128{vimu::firmware::exp_detail::kInverseFactorialQ62[k]} - ((sum * r) >> 62);
  }
  return n == 0 ? sum : (sum + (Native128{1} << (n - 1))) >> n;
}

TEST(Divide, ExpIsTheOneIn128BitArithmetic) {
  std::uint64_t state = 5;
  std::vector<Native128> inputs = {0,
                                   1,
                                   -1,
                                   Native128{44} << 62,
                                   (Native128{44} << 62) - 1,
                                   Native128{1} << 62,
                                   vimu::firmware::kLn2Q62,
                                   vimu::firmware::kLn2Q62 - 1,
                                   2 * Native128{vimu::firmware::kLn2Q62}};
  for (int n = 1; n < 64; ++n) {
    const Native128 multiple = Native128{vimu::firmware::kLn2Q62} * n;
    inputs.insert(inputs.end(), {multiple - 1, multiple, multiple + 1});
  }
  for (int i = 0; i < 20000; ++i) inputs.push_back(static_cast<Native128>(splitmix(state) % (NativeU128{45} << 62 >> 2) << 2) - 8);
  for (const Native128 x : inputs) {
    const auto value = vimu::firmware::exp_negative_q62(vimu::firmware::Int128(static_cast<std::int64_t>(x >> 64)) << 64 |
                                                        vimu::firmware::Int128(static_cast<std::uint64_t>(x)));
    const Native128 expected = exp_negative_q62_128(x);
    ASSERT_EQ(static_cast<std::uint64_t>(value), static_cast<std::uint64_t>(expected)) << static_cast<double>(x);
    ASSERT_EQ(static_cast<std::int64_t>(value >> 64), static_cast<std::int64_t>(expected >> 64));
  }
}

}  // namespace

namespace {

// floor(sqrt(v)) by its definition: s^2 <= v < (s + 1)^2, on both sides of the 2^124 switch.
TEST(Divide, TheIntegerSquareRootIsTheFloor) {
  std::uint64_t state = 6;
  std::vector<NativeU128> inputs = {1,
                                    2,
                                    3,
                                    4,
                                    15,
                                    16,
                                    17,
                                    NativeU128{1} << 124,
                                    (NativeU128{1} << 126) - 1,
                                    NativeU128{1} << 126,
                                    ~NativeU128{0},
                                    static_cast<NativeU128>(200) << 64,
                                    static_cast<NativeU128>(65535) << 64};
  for (int i = 0; i < 20000; ++i) {
    const NativeU128 v = ((static_cast<NativeU128>(splitmix(state)) << 64) | splitmix(state)) >> (splitmix(state) % 128U);
    inputs.push_back(v == 0 ? 1 : v);
  }
  for (const NativeU128 v : inputs) {
    const vimu::firmware::UInt128 value =
        (vimu::firmware::UInt128(static_cast<std::uint64_t>(v >> 64)) << 64) | vimu::firmware::UInt128(static_cast<std::uint64_t>(v));
    const NativeU128 s = vimu::firmware::isqrt(value);
    ASSERT_LE(s * s, v);
    if (s + 1 < (NativeU128{1} << 64)) {
      ASSERT_GT((s + 1) * (s + 1), v);
    }
  }
}

}  // namespace

namespace {

// dt / tau without a general 128-bit division, against 2^94 / (rate tau) in __int128, from a
// tau of a fraction of a nanosecond to the largest Q32.
TEST(Divide, TheStepOverTheTimeConstantIsTheOneIn128BitArithmetic) {
  std::uint64_t state = 8;
  std::vector<std::uint64_t> taus = {1, 2, 3, (std::uint64_t{1} << 30) - 1, std::uint64_t{1} << 30, (std::uint64_t{1} << 63) - 1};
  for (unsigned k = 0; k < 63; ++k)
    taus.insert(taus.end(), {std::uint64_t{1} << k, (std::uint64_t{1} << k) + 1, (std::uint64_t{1} << k) - 1});
  for (int i = 0; i < 3000; ++i) taus.push_back((splitmix(state) >> 1U) >> (splitmix(state) % 63U));
  for (const std::uint32_t rate : {1U, 2U, 100U, 200U, 1000U, 65535U, 0xFFFFFFFFU}) {
    for (const std::uint64_t tau : taus) {
      if (tau == 0) continue;
      const NativeU128 expected = (NativeU128{1} << 94) / (static_cast<NativeU128>(rate) * tau);
      const auto value = vimu::firmware::step_over_time_constant_q62(rate, tau);
      ASSERT_EQ(static_cast<std::uint64_t>(value), static_cast<std::uint64_t>(expected)) << rate << " " << tau;
      ASSERT_EQ(static_cast<std::uint64_t>(value >> 64), static_cast<std::uint64_t>(expected >> 64)) << rate << " " << tau;
    }
  }
}

}  // namespace

namespace {

// The compile-time divisors the firmware uses, inlined, against `/`.
template <std::uint64_t kDivisor>
void check_constant_divisor(std::uint64_t& state) {
  constexpr auto kSigned = static_cast<std::int64_t>(kDivisor);
  for (const std::uint64_t x : dividends_for(kDivisor, state)) {
    ASSERT_EQ(vimu::firmware::divide_by<kDivisor>(x), x / kDivisor) << x << " / " << kDivisor;
    for (const std::int64_t s : {static_cast<std::int64_t>(x), -static_cast<std::int64_t>(x >> 1U), INT64_MIN, INT64_MAX}) {
      ASSERT_EQ(vimu::firmware::signed_divide_by<kDivisor>(s), s / kSigned) << s << " / " << kDivisor;
    }
  }
}

TEST(Divide, TheFirmwaresConstantDivisorsAreThoseOfTheDivideOperator) {
  std::uint64_t state = 9;
  check_constant_divisor<2>(state);
  check_constant_divisor<6>(state);
  check_constant_divisor<20>(state);
  check_constant_divisor<24>(state);
  check_constant_divisor<40>(state);
  check_constant_divisor<120>(state);
  check_constant_divisor<1000000000>(state);
}

}  // namespace
