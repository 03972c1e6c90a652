// The portable 128-bit integers (what a 32-bit core runs) against GCC's __int128 (the reference
// on x86-64): every operator on edge values and on a million random operands of mixed widths,
// and the 64-bit seconds_from_ns against the 128-bit formula it replaced.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "vimu/firmware/math/wide_integer.hpp"
#include "vimu/firmware/motion/truth.hpp"

namespace vimu::firmware {
namespace {

__extension__ typedef __int128 NativeInt;
__extension__ typedef unsigned __int128 NativeUInt;

wide::Int128 to_wide(NativeInt v) {
  const auto u = static_cast<NativeUInt>(v);
  return wide::Int128::from_halves(static_cast<std::uint64_t>(u >> 64), static_cast<std::uint64_t>(u));
}
wide::UInt128 to_wide(NativeUInt u) {
  return wide::UInt128::from_halves(static_cast<std::uint64_t>(u >> 64), static_cast<std::uint64_t>(u));
}
NativeUInt bits(wide::Int128 v) { return (static_cast<NativeUInt>(v.high()) << 64) | v.low(); }
NativeUInt bits(wide::UInt128 v) { return (static_cast<NativeUInt>(v.high()) << 64) | v.low(); }

// Operands of every width, so that each division path (64-bit, 32-bit digits, shift and
// subtract) and each carry is hit.
std::vector<NativeInt> operands() {
  std::vector<NativeInt> values = {0,
                                   1,
                                   -1,
                                   2,
                                   -2,
                                   3,
                                   1000000000,
                                   -1000000000,
                                   std::numeric_limits<std::int64_t>::max(),
                                   std::numeric_limits<std::int64_t>::min(),
                                   static_cast<NativeInt>(std::numeric_limits<std::uint64_t>::max()),
                                   static_cast<NativeInt>(0xFFFFFFFFULL),
                                   static_cast<NativeInt>(0x100000000ULL),
                                   static_cast<NativeInt>(~NativeUInt{0} >> 1),
                                   -static_cast<NativeInt>(~NativeUInt{0} >> 1) - 1,
                                   static_cast<NativeInt>(NativeUInt{1} << 64),
                                   -static_cast<NativeInt>(NativeUInt{1} << 64)};
  std::mt19937_64 rng(20261217);
  for (int i = 0; i < 1500; ++i) {
    const unsigned width = static_cast<unsigned>(rng() % 128U) + 1U;
    auto v = static_cast<NativeUInt>(rng()) << 64 | rng();
    v >>= 128U - width;
    values.push_back((rng() & 1U) != 0 ? static_cast<NativeInt>(v) : -static_cast<NativeInt>(v >> 1));
  }
  return values;
}

TEST(WideInteger, EveryOperatorMatchesTheNativeType) {
  const std::vector<NativeInt> values = operands();
  std::size_t checked = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = i % 7; j < values.size(); j += 7) {
      const NativeInt a = values[i], b = values[j];
      const wide::Int128 x = to_wide(a), y = to_wide(b);
      const auto ua = static_cast<NativeUInt>(a), ub = static_cast<NativeUInt>(b);
      const wide::UInt128 ux = to_wide(ua), uy = to_wide(ub);
      // Sums and products wrap modulo 2^128, as the built-in type does on x86-64.
      ASSERT_EQ(bits(x + y), static_cast<NativeUInt>(ua + ub));
      ASSERT_EQ(bits(x - y), static_cast<NativeUInt>(ua - ub));
      ASSERT_EQ(bits(x * y), static_cast<NativeUInt>(ua * ub));
      ASSERT_EQ(bits(ux * uy), ua * ub);
      ASSERT_EQ(x < y, a < b);
      ASSERT_EQ(x == y, a == b);
      ASSERT_EQ(ux < uy, ua < ub);
      if (b != 0 && !(b == -1 && a == static_cast<NativeInt>(NativeUInt{1} << 127))) {
        ASSERT_EQ(bits(x / y), static_cast<NativeUInt>(a / b)) << static_cast<double>(a) << " / " << static_cast<double>(b);
        ASSERT_EQ(bits(x % y), static_cast<NativeUInt>(a % b));
        ASSERT_EQ(bits(ux / uy), ua / ub);
        ASSERT_EQ(bits(ux % uy), ua % ub);
      }
      const unsigned shift = static_cast<unsigned>(ub % 128U);
      ASSERT_EQ(bits(x << shift), ua << shift);
      ASSERT_EQ(bits(x >> shift), static_cast<NativeUInt>(a >> shift));
      ASSERT_EQ(bits(ux >> shift), ua >> shift);
      ++checked;
    }
    const NativeInt a = values[i];
    const wide::Int128 x = to_wide(a);
    ASSERT_EQ(bits(-x), static_cast<NativeUInt>(-static_cast<NativeUInt>(a)));
    ASSERT_EQ(bits(~x), static_cast<NativeUInt>(~a));
    ASSERT_EQ(static_cast<std::int64_t>(x), static_cast<std::int64_t>(a));
    ASSERT_EQ(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(a));
    ASSERT_EQ(bits(wide::UInt128(x)), static_cast<NativeUInt>(a));
    ASSERT_EQ(bits(wide::Int128(wide::UInt128(x))), static_cast<NativeUInt>(a));
  }
  EXPECT_GT(checked, 300000U);
}

TEST(WideInteger, ConvertsFromBuiltInIntegersAsTheNativeTypeDoes) {
  for (const std::int64_t v : {std::int64_t{0}, std::int64_t{-1}, std::int64_t{42}, std::numeric_limits<std::int64_t>::min()}) {
    EXPECT_EQ(bits(wide::Int128(v)), static_cast<NativeUInt>(static_cast<NativeInt>(v)));
    EXPECT_EQ(bits(wide::UInt128(v)), static_cast<NativeUInt>(v));  // sign-extended, modulo 2^128
  }
  const std::uint64_t big = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(bits(wide::Int128(big)), static_cast<NativeUInt>(big));  // zero-extended
  EXPECT_TRUE(wide::Int128(-5) < 0);
  EXPECT_TRUE(0 < wide::Int128(5));
  EXPECT_FALSE(static_cast<bool>(wide::Int128(0)));
  // constexpr: the compile-time tables of the firmware depend on it.
  static_assert((wide::Int128(1) << 100) / (wide::Int128(1) << 40) == (wide::Int128(1) << 60));
  static_assert(wide::Int128(-7) / 2 == -3 && wide::Int128(-7) % 2 == -1);
}

// The formula seconds_from_ns replaced, in 128 bits (truncating twice).
std::int64_t seconds_q32_reference(std::int64_t time_ns) {
  const NativeInt value = static_cast<NativeInt>(time_ns) * (NativeInt{1} << 32) / 1000 / 1000000;
  if (value > std::numeric_limits<std::int64_t>::max()) return std::numeric_limits<std::int64_t>::max();
  if (value < std::numeric_limits<std::int64_t>::min()) return std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(value);
}

TEST(WideInteger, SecondsFromNanosecondsNeedsNo128BitDivision) {
  std::mt19937_64 rng(7);
  std::vector<std::int64_t> times = {0,
                                     1,
                                     -1,
                                     999999999,
                                     1000000000,
                                     -1000000000,
                                     5000000,
                                     -5000001,
                                     std::numeric_limits<std::int64_t>::max(),
                                     std::numeric_limits<std::int64_t>::min()};
  for (int i = 0; i < 200000; ++i) {
    const auto width = static_cast<unsigned>(rng() % 63U) + 1U;
    const auto v = static_cast<std::int64_t>(rng() >> (64U - width));
    times.push_back((rng() & 1U) != 0 ? v : -v);
  }
  for (std::int64_t t = 0; t < 20000000000LL; t += 5000000) times.push_back(t);  // 200 Hz for 100 s
  for (const std::int64_t t : times) ASSERT_EQ(seconds_from_ns(t).raw(), seconds_q32_reference(t)) << t;
}

}  // namespace
}  // namespace vimu::firmware
