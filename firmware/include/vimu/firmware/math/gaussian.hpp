#pragma once
// Standard normal draws in integer arithmetic: the ziggurat of Marsaglia & Tsang (2000)
// with 256 layers. The layer table is built at compile time from that paper's r and v with
// this folder's integer exp/ln/sqrt; tests rebuild it in long double and check the draws'
// moments, tails, distribution (Kolmogorov-Smirnov) and autocorrelation.
// Fast path (about 99% of draws): one 64-bit draw, one table load, one multiply.
#include <array>
#include <cstdint>

#include "vimu/firmware/math/exp_log.hpp"
#include "vimu/firmware/math/fixed_point.hpp"
#include "vimu/firmware/math/random.hpp"

namespace vimu::firmware {

namespace ziggurat {

inline constexpr int kLayers = 256;
inline constexpr unsigned kMantissaBits = 55;  // uniform bits per draw (64 - 8 layer bits - 1 sign bit)
// Start of the tail r and the area of every layer v (for the unnormalized density
// f(x) = exp(-x^2/2)), from Marsaglia & Tsang, "The Ziggurat Method for Generating Random
// Variables", Journal of Statistical Software 5(8), 2000: r = 3.6541528853610088,
// v = 0.00492867323399.
inline constexpr std::int64_t kTailStartQ60 = 4212951442653865477;  // r * 2^60
inline constexpr std::int64_t kTailStartQ32 = static_cast<std::int64_t>((kTailStartQ60 + (1LL << 27)) >> 28);
inline constexpr std::int64_t kLayerAreaQ62 = 22729493442588981;  // v * 2^62

// Where __int128 is native (x86-64) the tables hold what every draw needs ready-made; without it
// (a microcontroller, where the 6 KB of tables did not fit the flash budget) they hold the layer
// edges in Q62 and the densities of the rare wedge test are computed from them when needed:
// the same values, bit for bit (density(), x_q32()).
inline constexpr bool kCompactTables = !kNativeInt128;

struct Tables {
  std::array<std::int64_t, kCompactTables ? 0 : kLayers + 1> x_q32{};          // layer edges, x[0] = v / f(r), x[1] = r, x[256] = 0
  std::array<std::uint64_t, kCompactTables ? 0 : kLayers> inner_ratio{};       // floor(x[i+1] / x[i] * 2^55): the fast-accept bound
  std::array<std::uint32_t, kCompactTables ? kLayers : 0> inner_ratio_high{};  // its top 32 bits (>> 23)
  std::array<std::int64_t, kCompactTables ? 0 : kLayers + 1> density_q62{};    // f(x[i])
  std::array<std::uint64_t, kCompactTables ? kLayers + 1 : 0> x_q62{};         // the edges as built (all < 2^64)
  // Per layer, the wedge pre-test's interval [a, b] of h = x^2 / 2 (Q32) and E(a), E(b), E the
  // firmware's exp(-h) in Q62 (wedge_pretest below).
  std::array<std::int64_t, kCompactTables ? 0 : kLayers> wedge_a_q32{}, wedge_b_q32{}, wedge_exp_a_q62{}, wedge_exp_b_q62{};
};

// exp(-x^2 / 2) of a layer edge in Q62; x < 4 fits a uint64 in Q62, so x^2 fits a uint128.
constexpr Int128 density_of_edge(Int128 x_q62) {
  const auto x = static_cast<std::uint64_t>(x_q62);
  const UnsignedProduct square = multiply_unsigned(x, x);  // x^2 >> 63 (< 2^65), from the halves
  return exp_negative_q62((static_cast<Int128>(square.high >> 63U) << 64) | static_cast<Int128>((square.high << 1U) | (square.low >> 63U)));
}

// h = x^2 / 2 in Q32 for x in Q32 (floor), as the wedge test forms it.
constexpr std::int64_t half_square_q32(std::int64_t x_q32) {
  return static_cast<std::int64_t>(multiply_shift_unsigned(static_cast<std::uint64_t>(x_q32), static_cast<std::uint64_t>(x_q32), 33));
}
// The lower end of a wedge's h interval is taken this many Q32 units below the inner edge: a
// wedge's x is at most a few units below it (the edges' Q32 rounding); wedge_pretest checks anyway.
inline constexpr std::int64_t kWedgeSlackQ32 = 16;

// Built in 128-bit Q62 throughout (the recursion amplifies rounding), stored rounded.
consteval Tables make_tables() {
  Tables t;
  auto f = density_of_edge;
  std::array<Int128, kLayers + 1> x{};
  const Int128 v = kLayerAreaQ62;
  x[1] = Int128{kTailStartQ60} << 2;
  x[0] = (v << 62) / f(x[1]);  // v / f(r)
  for (std::size_t i = 1; i + 1 < kLayers; ++i) {
    // x[i+1] = sqrt(-2 ln(v / x[i] + f(x[i])))
    const Int128 sum = ((v << 62) / x[i]) + f(x[i]);
    if (sum >= (Int128{1} << 62)) break;  // (cannot happen with the published r and v)
    const Int128 minus_two_log = -2 * log_of_fraction_q62(static_cast<std::uint64_t>(sum << 2));
    x[i + 1] = static_cast<Int128>(isqrt(static_cast<UInt128>(minus_two_log) << 62));
  }
  x[kLayers] = 0;
  for (std::size_t i = 0; i <= kLayers; ++i) {
    if constexpr (kCompactTables) {
      t.x_q62[i] = static_cast<std::uint64_t>(x[i]);
    } else {
      t.x_q32[i] = static_cast<std::int64_t>(round_shift(x[i], 30));
      t.density_q62[i] = static_cast<std::int64_t>(f(x[i]));
    }
  }
  if constexpr (!kCompactTables) {
    for (std::size_t i = 1; i < kLayers; ++i) {
      const std::int64_t inner = t.x_q32[i + 1] > kWedgeSlackQ32 ? t.x_q32[i + 1] - kWedgeSlackQ32 : 0;
      t.wedge_a_q32[i] = half_square_q32(inner);
      t.wedge_b_q32[i] = half_square_q32(t.x_q32[i]);
      t.wedge_exp_a_q62[i] = static_cast<std::int64_t>(exp_negative_q62(Int128{t.wedge_a_q32[i]} << 30));
      t.wedge_exp_b_q62[i] = static_cast<std::int64_t>(exp_negative_q62(Int128{t.wedge_b_q32[i]} << 30));
    }
  }
  for (std::size_t i = 0; i < kLayers; ++i) {
    const auto ratio = static_cast<std::uint64_t>((static_cast<UInt128>(x[i + 1]) << kMantissaBits) / static_cast<UInt128>(x[i]));
    if constexpr (kCompactTables) {
      t.inner_ratio_high[i] = static_cast<std::uint32_t>(ratio >> (kMantissaBits - 32));
    } else {
      t.inner_ratio[i] = ratio;
    }
  }
  return t;
}

inline constexpr Tables kTables = make_tables();

// Layer edge i in Q32 (rounded half up from the Q62 edge, as the full tables store it).
constexpr std::int64_t edge_q32(std::size_t i) {
  if constexpr (kCompactTables) {
    return static_cast<std::int64_t>((kTables.x_q62[i] + (std::uint64_t{1} << 29)) >> 30);
  } else {
    return kTables.x_q32[i];
  }
}
// The fast-accept bound of a layer as built (compact tables: computed, about once in 2^32 draws).
std::uint64_t inner_ratio_of(std::size_t layer);
// mantissa < inner_ratio[layer]: the fast accept. The compact tables decide it from the top 32
// bits, and only when those are equal compute the bound.
inline bool below_inner_ratio(std::size_t layer, std::uint64_t mantissa) {
  if constexpr (kCompactTables) {
    const std::uint32_t high = kTables.inner_ratio_high[layer];
    const auto mantissa_high = static_cast<std::uint32_t>(mantissa >> (kMantissaBits - 32));
    if (mantissa_high != high) [[likely]]
      return mantissa_high < high;
    return mantissa < inner_ratio_of(layer);
  } else {
    return mantissa < kTables.inner_ratio[layer];
  }
}
// f(x[i]) in Q62.
inline std::int64_t edge_density_q62(std::size_t i) {
  if constexpr (kCompactTables) {
    return static_cast<std::int64_t>(density_of_edge(Int128{kTables.x_q62[i]}));
  } else {
    return kTables.density_q62[i];
  }
}

}  // namespace ziggurat

namespace ziggurat {
// The wedge's decision, y < E(h) with E(h) = exp_negative(h) (Q62; h = x^2 / 2 in Q32), decided
// without computing E where bounds suffice. exp(-h) is convex, so on the layer's interval
// [a, b] it lies below the chord through (a, e^-a), (b, e^-b) and above its tangents at a and b.
// With |E - exp| <= kWedgeExpErrorQ62 (checked densely against long double in the tests, where
// it is below 2^-10 of this bound), in exact 128-bit cross-multiplied comparisons:
//   y >= chord_E(h) + 2 err                    -> y >= E(h): reject
//   y <  (E(b) - err)(1 + b - h) - err, or the same with the tangent at a -> y < E(h): accept
// else (about 0.3 % of wedges), or where h falls outside [a, b], E itself. Same decisions, so the
// same draws, bit for bit; where the tables are compact (a microcontroller) E always.
enum class WedgeDecision : std::uint8_t { Accept, Reject, Undecided };
inline constexpr std::int64_t kWedgeExpErrorQ62 = std::int64_t{1} << 20;
WedgeDecision wedge_pretest(std::size_t layer, std::int64_t half_square_q32, std::int64_t y_q62);
// The whole decision: the pre-test, then E where it is undecided.
bool wedge_accepts(std::size_t layer, std::int64_t half_square_q32, std::int64_t y_q62);

// The rare paths (about 1 % of draws): the tail beyond r and the wedges between layers.
// Kept out of line so that the fast path stays small enough to inline.
Q32 draw_slow_path(Xoshiro256& rng, std::uint64_t first_bits);
}  // namespace ziggurat

// One N(0, 1) draw in Q32 from `rng`.
inline Q32 standard_normal(Xoshiro256& rng) {
  using namespace ziggurat;
  const std::uint64_t bits = rng.next();
  const auto layer = static_cast<std::size_t>(bits & 0xFFU);
  const std::uint64_t mantissa = bits >> (64U - kMantissaBits);
  if (below_inner_ratio(layer, mantissa)) [[likely]] {
    const auto x = static_cast<std::int64_t>(multiply_shift_unsigned(mantissa, static_cast<std::uint64_t>(edge_q32(layer)), kMantissaBits));
    return Q32::from_raw(((bits >> 8U) & 1U) != 0 ? -x : x);
  }
  return draw_slow_path(rng, bits);
}

}  // namespace vimu::firmware
