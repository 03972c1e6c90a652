// Fixed-point arithmetic, trig, exp/ln and the ziggurat tables against long double.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "vimu/firmware/math/exp_log.hpp"
#include "vimu/firmware/math/fixed_point.hpp"
#include "vimu/firmware/math/gaussian.hpp"
#include "vimu/firmware/math/trig.hpp"

namespace vimu::firmware {
namespace {

constexpr long double kPi = 3.14159265358979323846264338327950288L;
long double q(std::int64_t raw, int bits) { return std::ldexp(static_cast<long double>(raw), -bits); }

TEST(FixedPoint, RoundingIsHalfUpAndSaturates) {
  EXPECT_EQ(Q32::from_ratio(1, 3).raw(), 1431655765);    // 2^32 / 3 = 1431655765.33
  EXPECT_EQ(Q32::from_ratio(2, 3).raw(), 2863311531);    // .67 rounds up
  EXPECT_EQ(Q32::from_ratio(-2, 3).raw(), -2863311531);  // symmetric for ratios
  EXPECT_EQ(round_shift(3, 1), 2);                       // 1.5 -> 2
  EXPECT_EQ(round_shift(-3, 1), -1);                     // -1.5 -> -1 (half up)
  EXPECT_EQ(round_shift(-5, 1), -2);                     // -2.5 -> -2
  EXPECT_EQ((Q32::max() + Q32::from_int(1)).raw(), kInt64Max);
  EXPECT_EQ((Q32::min() - Q32::from_int(1)).raw(), kInt64Min);
  EXPECT_EQ((-Q32::min()).raw(), kInt64Max);
  EXPECT_EQ(Q32::from_int(std::int64_t{1} << 40).raw(), kInt64Max);
  EXPECT_EQ(multiply<32>(Q32::from_int(3), Q32::from_ratio(1, 2)).raw(), Q32::from_ratio(3, 2).raw());
  EXPECT_EQ(multiply<32>(Q32::from_int(1 << 30), Q32::from_int(1 << 30)).raw(), kInt64Max);
  EXPECT_EQ(Q62::from_raw(3).to<61>().raw(), 2);
  EXPECT_EQ(Q30::from_int(1).to<32>().raw(), Q32::from_int(1).raw());
  EXPECT_EQ(isqrt(static_cast<UInt128>(99)), 9U);
  EXPECT_EQ(isqrt(static_cast<UInt128>(100)), 10U);
  EXPECT_EQ(isqrt(static_cast<UInt128>(1) << 100), std::uint64_t{1} << 50);
  EXPECT_LT(std::fabs(q(sqrt(Q32::from_int(2)).raw(), 32) - std::sqrt(2.0L)), 3e-10L);
}

// wide_product (the signed 64 x 64 -> 128 product behind an empty asm on x86) against schoolbook
// multiplication of the magnitudes in 32-bit halves: edge values, and operands whose sign the
// compiler can see (non-negative, from a 128-bit value), the cases the asm is there for.
TEST(FixedPoint, WideProductIsTheExactSignedProduct) {
  auto reference = [](std::int64_t a, std::int64_t b) {
    const bool negative = (a < 0) != (b < 0);
    const std::uint64_t x = a < 0 ? 0 - static_cast<std::uint64_t>(a) : static_cast<std::uint64_t>(a);
    const std::uint64_t y = b < 0 ? 0 - static_cast<std::uint64_t>(b) : static_cast<std::uint64_t>(b);
    const std::uint64_t x0 = x & 0xFFFFFFFFU, x1 = x >> 32, y0 = y & 0xFFFFFFFFU, y1 = y >> 32;
    const std::uint64_t low = x0 * y0, middle_a = x1 * y0, middle_b = x0 * y1, high = x1 * y1;
    const std::uint64_t carry = ((low >> 32) + (middle_a & 0xFFFFFFFFU) + (middle_b & 0xFFFFFFFFU)) >> 32;
    const std::uint64_t product_high = high + (middle_a >> 32) + (middle_b >> 32) + carry;
    const std::uint64_t product_low = low + (middle_a << 32) + (middle_b << 32);
    const UInt128 magnitude = (static_cast<UInt128>(product_high) << 64) | product_low;
    return negative ? static_cast<Int128>(0 - magnitude) : static_cast<Int128>(magnitude);
  };
  const std::int64_t edges[] = {0,
                                1,
                                -1,
                                2,
                                -2,
                                kInt64Max,
                                kInt64Min,
                                kInt64Min + 1,
                                std::int64_t{1} << 62,
                                -(std::int64_t{1} << 62),
                                3037000499,
                                -3037000500,
                                0x123456789ABCDEF};
  for (std::int64_t a : edges) {
    for (std::int64_t b : edges) EXPECT_TRUE(wide_product(a, b) == reference(a, b)) << a << " * " << b;
  }
  Xoshiro256 rng(42);
  for (int i = 0; i < 20000; ++i) {
    const auto a = static_cast<std::int64_t>(rng.next());
    const std::uint64_t bits = rng.next();
    const auto non_negative = static_cast<std::int64_t>(bits >> 1);                             // known >= 0
    const auto from_wide = static_cast<std::int64_t>(round_shift(Int128{a} * (i % 7 + 1), 3));  // a 128-bit value's low half
    EXPECT_TRUE(wide_product(a, non_negative) == reference(a, non_negative)) << a << " * " << non_negative;
    EXPECT_TRUE(wide_product(from_wide, a) == reference(from_wide, a)) << from_wide << " * " << a;
  }
  static_assert(wide_product(kInt64Min, kInt64Min) == Int128{1} << 126);  // compile time: no asm
}

TEST(Trig, ConstantsAreNearest) {
  EXPECT_LE(std::fabs(q(kPiQ60, 60) - kPi), std::ldexp(1.0L, -61));
  EXPECT_LE(std::fabs(q(kTwoPiQ30, 30) - 2 * kPi), std::ldexp(1.0L, -31));
  EXPECT_LE(std::fabs(static_cast<long double>(kInverseTwoPiQ64) - std::ldexp(1.0L, 64) / (2 * kPi)), 1.0L);
  EXPECT_LE(std::fabs(q(kDegreeQ62, 62) - kPi / 180), std::ldexp(1.0L, -63));
  EXPECT_LE(std::fabs(q(kLn2Q62, 62) - std::log(2.0L)), std::ldexp(1.0L, -63));
}

// The documented maximum error of sin_cos: 2e-12 (measured about 1e-12).
TEST(Trig, MaximumErrorBelowDocumentedBound) {
  long double worst = 0;
  for (std::uint64_t a = 0; a < (std::uint64_t{1} << 32); a += 65521) {
    const SinCos sc = sin_cos({static_cast<std::uint32_t>(a)});
    const long double angle = static_cast<long double>(a) * 2 * kPi / 4294967296.0L;
    worst = std::max(worst, std::fabs(q(sc.sin.raw(), 62) - std::sin(angle)));
    worst = std::max(worst, std::fabs(q(sc.cos.raw(), 62) - std::cos(angle)));
  }
  for (std::uint32_t a : {0U, 1U << 30, 1U << 31, 3U << 30, 0xFFFFFFFFU, 0x00FFFFFFU, 0x01000000U}) {
    const SinCos sc = sin_cos({a});
    const long double angle = static_cast<long double>(a) * 2 * kPi / 4294967296.0L;
    worst = std::max(worst, std::fabs(q(sc.sin.raw(), 62) - std::sin(angle)));
  }
  EXPECT_LT(worst, 2e-12L);
  EXPECT_EQ(sin_cos({1U << 30}).sin.raw(), std::int64_t{1} << 62);  // sin(pi/2) = 1 exactly
}

TEST(Trig, RadiansToBinaryAngle) {
  for (long double radians : {0.0L, 0.1L, 1.0L, -1.0L, 3.0L, 100.0L, -250.5L, 7200.0L}) {
    const auto raw = static_cast<std::int64_t>(std::llround(std::ldexp(radians, 32)));
    const BinaryAngle angle = angle_from_radians(Q32::from_raw(raw));
    const SinCos sc = sin_cos(angle);
    EXPECT_NEAR(static_cast<double>(q(sc.sin.raw(), 62)), static_cast<double>(std::sin(radians)), 5e-9) << radians;
  }
}

TEST(ExpLog, MatchLongDouble) {
  for (long double x : {0.0L, 1e-9L, 0.001L, 0.5L, 0.6931471805599453L, 1.0L, 3.3L, 6.7L, 20.0L, 40.0L}) {
    const auto raw = static_cast<std::int64_t>(std::llround(std::ldexp(x, 32)));
    const long double exact = std::exp(-q(raw, 32));
    EXPECT_NEAR(static_cast<double>(q(exp_negative(Q32::from_raw(raw)).raw(), 62)), static_cast<double>(exact), 1e-17) << x;
  }
  for (std::uint64_t u : {1ULL, 2ULL, 12345ULL, 1ULL << 32, 0x8000000000000000ULL, 0xFFFFFFFFFFFFFFFFULL, 0x123456789ABCDEFULL}) {
    const long double exact = std::log(std::ldexp(static_cast<long double>(u), -64));
    EXPECT_NEAR(static_cast<double>(q(log_of_fraction(u).raw(), 32)), static_cast<double>(exact), 3e-10) << u;
  }
}

// The compile-time ziggurat table against a long double construction from r and v.
TEST(Ziggurat, TablesMatchLongDouble) {
  const long double r = 3.6541528853610088L;
  const long double v = 0.00492867323399L;
  auto f = [](long double x) { return std::exp(-x * x / 2); };
  long double x[257];
  x[1] = r;
  x[0] = v / f(r);
  for (int i = 1; i < 255; ++i) x[i + 1] = std::sqrt(-2 * std::log(v / x[i] + f(x[i])));
  x[256] = 0;
  const auto& tables = ziggurat::kTables;
  for (int i = 0; i <= 256; ++i) {
    EXPECT_NEAR(static_cast<double>(q(tables.x_q32[static_cast<std::size_t>(i)], 32)), static_cast<double>(x[i]), 2e-8) << i;
  }
  // The top layer must close the ziggurat: its area x[255] (1 - f(x[255])) equals v.
  EXPECT_NEAR(static_cast<double>(x[255] * (1 - f(x[255]))), static_cast<double>(v), 1e-9);
}

// The wedge pre-test's premise: the firmware's exp(-h) is within kWedgeExpErrorQ62 of the true
// value wherever a wedge evaluates it (h = x^2 / 2 up to the tail's start, 6.68), here with a
// factor 1024 to spare, on a dense grid and at every layer's interval ends.
TEST(ExpLog, DenseAccuracyOverTheWedgesIsFarWithinThePretestsBound) {
  const long double bound = std::ldexp(static_cast<long double>(ziggurat::kWedgeExpErrorQ62), -62) / 1024;
  long double worst = 0;
  auto check = [&](std::int64_t h_q32) {
    const long double exact = std::exp(-q(h_q32, 32));
    worst = std::max(worst, std::fabs(q(exp_negative(Q32::from_raw(h_q32)).raw(), 62) - exact));
  };
  for (std::int64_t h = 0; h < (std::int64_t{7} << 32); h += 140737) check(h);  // 213,000 points
  for (std::size_t i = 1; i < 256; ++i) {
    check(ziggurat::kTables.wedge_a_q32[i]);
    check(ziggurat::kTables.wedge_b_q32[i]);
  }
  EXPECT_LT(worst, bound) << "worst " << static_cast<double>(worst);
  std::printf("exp(-h) on the wedges: worst error %.2f Q62 units (%.2e)\n", static_cast<double>(std::ldexp(worst, 62)),
              static_cast<double>(worst));
}

// The pre-test never contradicts the exact test y < E(h): on every layer, for uniform wedge
// points and for heights packed around the decision boundary (where a wrong bound would show).
// It decides most uniform wedge points, or it would not save the exp.
TEST(Ziggurat, WedgePretestAgreesWithTheExactTest) {
  using namespace ziggurat;
  Xoshiro256 rng(2026);
  long uniform = 0, decided = 0, boundary_decided = 0;
  for (std::size_t layer = 1; layer < 256; ++layer) {
    const std::uint64_t lowest_mantissa = kTables.inner_ratio[layer];
    const std::int64_t f_outer = kTables.density_q62[layer], f_inner = kTables.density_q62[layer + 1];
    for (int k = 0; k < 400; ++k) {
      const std::uint64_t span = (std::uint64_t{1} << kMantissaBits) - lowest_mantissa;
      const std::uint64_t mantissa = lowest_mantissa + rng.next() % span;
      const auto x =
          static_cast<std::int64_t>(multiply_shift_unsigned(mantissa, static_cast<std::uint64_t>(kTables.x_q32[layer]), kMantissaBits));
      const std::int64_t h = half_square_q32(x);
      const std::int64_t exact = exp_negative(Q32::from_raw(h)).raw();
      const std::int64_t y =
          f_outer + static_cast<std::int64_t>(multiply_shift_unsigned(static_cast<std::uint64_t>(f_inner - f_outer), rng.next() >> 2U, 62));
      const WedgeDecision d = wedge_pretest(layer, h, y);
      ++uniform;
      if (d != WedgeDecision::Undecided) {
        ++decided;
        ASSERT_EQ(d == WedgeDecision::Accept, y < exact) << "layer " << layer << " h " << h << " y " << y;
      }
      for (const std::int64_t offset :
           {std::int64_t{-3} << 21, std::int64_t{-1} << 21, (std::int64_t{-1} << 20) - 1, std::int64_t{-1}, std::int64_t{0},
            std::int64_t{1}, std::int64_t{1} << 20, std::int64_t{1} << 21, std::int64_t{3} << 21}) {
        const WedgeDecision near = wedge_pretest(layer, h, exact + offset);
        if (near == WedgeDecision::Undecided) continue;
        // Next to E(h) the bounds cannot decide (their margins are err, E's error is below err / 1024).
        ASSERT_GT(offset < 0 ? -offset : offset, 1) << "layer " << layer;
        ++boundary_decided;
        ASSERT_EQ(near == WedgeDecision::Accept, exact + offset < exact) << "layer " << layer << " offset " << offset;
      }
      ASSERT_EQ(wedge_accepts(layer, h, y), y < exact);
    }
    // The interval's ends, where the chord meets E, and points outside it, where the bounds do not
    // hold (the pre-test must leave them to E), with heights around E(h).
    const std::int64_t a = kTables.wedge_a_q32[layer], b = kTables.wedge_b_q32[layer];
    for (const std::int64_t h : {a, a + 1, b - 1, b, a - (std::int64_t{1} << 28), b + (std::int64_t{1} << 28)}) {
      if (h < 0) continue;
      const std::int64_t exact = exp_negative(Q32::from_raw(h)).raw();
      for (const std::int64_t offset : {std::int64_t{-1} << 40, std::int64_t{-1} << 30, std::int64_t{-1}, std::int64_t{0},
                                        std::int64_t{1} << 30, std::int64_t{1} << 40}) {
        const WedgeDecision d = wedge_pretest(layer, h, exact + offset);
        if (d != WedgeDecision::Undecided) {
          ASSERT_EQ(d == WedgeDecision::Accept, offset < 0) << "layer " << layer << " h " << h;
        }
      }
    }
  }
  EXPECT_GT(decided, uniform * 9 / 10) << decided << " of " << uniform;
  long double fast_accept = 0;  // the share of draws that never reach the slow path
  for (std::size_t layer = 0; layer < 256; ++layer) fast_accept += std::ldexp(static_cast<long double>(kTables.inner_ratio[layer]), -55);
  std::printf(
      "wedge pre-test: %ld of %ld uniform wedge points decided; %ld decided near E(h), all agreeing; "
      "slow path in %.2f %% of draws\n",
      decided, uniform, boundary_decided, static_cast<double>(100 - fast_accept / 256 * 100));
}

TEST(Random, StreamsFromJumpsDiffer) {
  Xoshiro256 a(7);
  Xoshiro256 b = a;
  b.jump();
  EXPECT_NE(a.state(), b.state());
  int equal = 0;
  for (int i = 0; i < 1000; ++i) equal += a.next() == b.next() ? 1 : 0;
  EXPECT_EQ(equal, 0);
  Xoshiro256 c(7);
  EXPECT_EQ(Xoshiro256(7).next(), c.next());  // deterministic from the seed
}

}  // namespace
}  // namespace vimu::firmware
