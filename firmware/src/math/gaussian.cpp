#include "vimu/firmware/math/gaussian.hpp"

namespace vimu::firmware::ziggurat {

std::uint64_t inner_ratio_of(std::size_t layer) {
  if constexpr (kCompactTables) {
    // (x[i+1] << 55) / x[i] as one 128 / 64 division: x[i+1] < x[i], so the quotient fits.
    const std::uint64_t inner = kTables.x_q62[layer + 1];
    return divide_128_by_64(inner >> (64U - kMantissaBits), inner << kMantissaBits, kTables.x_q62[layer]);
  } else {
    return kTables.inner_ratio[layer];
  }
}

WedgeDecision wedge_pretest(std::size_t layer, std::int64_t h, std::int64_t y) {
  if constexpr (kCompactTables) {
    return WedgeDecision::Undecided;
  } else {
    const std::int64_t a = kTables.wedge_a_q32[layer], b = kTables.wedge_b_q32[layer];
    if (layer == 0 || h < a || h > b || a >= b) return WedgeDecision::Undecided;
    const std::int64_t exp_a = kTables.wedge_exp_a_q62[layer], exp_b = kTables.wedge_exp_b_q62[layer];
    constexpr std::int64_t kErr = kWedgeExpErrorQ62;
    constexpr Int128 kOneQ32 = Int128{1} << 32;
    // y - 2 err >= exp_a + (exp_b - exp_a)(h - a) / (b - a), times (b - a) > 0.
    if ((Int128{y} - 2 * kErr - exp_a) * (b - a) >= Int128{exp_b - exp_a} * (h - a)) return WedgeDecision::Reject;
    // y + err < (exp_b - err)(1 + (b - h)) and (exp_a - err)(1 - (h - a)), times 2^32.
    const Int128 scaled_y = (Int128{y} + kErr) * kOneQ32;
    if (scaled_y < Int128{exp_b - kErr} * (kOneQ32 + (b - h)) || scaled_y < Int128{exp_a - kErr} * (kOneQ32 - (h - a))) {
      return WedgeDecision::Accept;
    }
    return WedgeDecision::Undecided;
  }
}

bool wedge_accepts(std::size_t layer, std::int64_t half_square_q32, std::int64_t y_q62) {
  const WedgeDecision decision = wedge_pretest(layer, half_square_q32, y_q62);
  if (decision != WedgeDecision::Undecided) return decision == WedgeDecision::Accept;
  return y_q62 < exp_negative(Q32::from_raw(half_square_q32)).raw();
}

Q32 draw_slow_path(Xoshiro256& rng, std::uint64_t bits) {
  for (;;) {
    const auto layer = static_cast<std::size_t>(bits & 0xFFU);
    const bool negative = ((bits >> 8U) & 1U) != 0;
    const std::uint64_t mantissa = bits >> (64U - kMantissaBits);
    const auto x = static_cast<std::int64_t>(multiply_shift_unsigned(mantissa, static_cast<std::uint64_t>(edge_q32(layer)), kMantissaBits));
    if (below_inner_ratio(layer, mantissa)) return Q32::from_raw(negative ? -x : x);
    if (layer == 0) {
      // The tail beyond r (Marsaglia 1964): x = -ln(U1) / r, y = -ln(U2), accept if 2y > x^2.
      // In 64-bit words: -ln U >= 0 is below 45 in Q32, so (-ln U << 32) / r needs one 128 / 64
      // division with a quotient below 2^37, and x^2 >> 32 < 2^42.
      for (;;) {
        const auto minus_log = static_cast<std::uint64_t>(-log_of_fraction(rng.next() | 1U).raw());
        const auto tail_x =
            static_cast<std::int64_t>(divide_128_by_64(minus_log >> 32U, minus_log << 32U, static_cast<std::uint64_t>(kTailStartQ32)));
        const std::int64_t tail_y = -log_of_fraction(rng.next() | 1U).raw();
        const auto x_squared =
            static_cast<std::int64_t>(multiply_shift_unsigned(static_cast<std::uint64_t>(tail_x), static_cast<std::uint64_t>(tail_x), 32));
        if (2 * tail_y > x_squared) {
          const std::int64_t value = kTailStartQ32 + tail_x;
          return Q32::from_raw(negative ? -value : value);
        }
      }
    }
    // The wedge between layer edges: accept if a uniform height lies under the density.
    const std::int64_t f_outer = edge_density_q62(layer);
    const std::int64_t f_inner = edge_density_q62(layer + 1);
    const std::uint64_t height_bits = rng.next() >> 2U;  // uniform in Q62 [0, 1)
    // f_inner > f_outer (nearer the centre), height < 2^62 and 0 <= x < 2^36: unsigned products.
    const std::int64_t y =
        f_outer + static_cast<std::int64_t>(multiply_shift_unsigned(static_cast<std::uint64_t>(f_inner - f_outer), height_bits, 62));
    if (wedge_accepts(layer, half_square_q32(x), y)) return Q32::from_raw(negative ? -x : x);
    bits = rng.next();
  }
}

}  // namespace vimu::firmware::ziggurat
