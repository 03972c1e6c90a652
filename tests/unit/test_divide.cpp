// UnsignedDivisor (firmware/math/divide.hpp) against the `/` and `%` operators, for the divisors
// the firmware uses and random ones, at the edges of the proven range and beyond it. Built into
// both the native test program and vimu_portable_tests (the Cortex-M arithmetic on x86).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "vimu/firmware/math/divide.hpp"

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
  std::vector<std::uint64_t> x = {0, 1, d - 1, d, d + 1, 2 * d - 1, 2 * d, (std::uint64_t{1} << 62) - 1,
                                  (std::uint64_t{1} << 63) - 1, std::uint64_t{1} << 63, ~std::uint64_t{0}};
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
