#include "vimu/firmware/math/gaussian.hpp"

namespace vimu::firmware::ziggurat {

Q32 draw_slow_path(Xoshiro256& rng, std::uint64_t bits) {
  for (;;) {
    const auto layer = static_cast<std::size_t>(bits & 0xFFU);
    const bool negative = ((bits >> 8U) & 1U) != 0;
    const std::uint64_t mantissa = bits >> (64U - kMantissaBits);
    const auto x = static_cast<std::int64_t>(
        (static_cast<UInt128>(mantissa) * static_cast<UInt128>(edge_q32(layer))) >> kMantissaBits);
    if (mantissa < kTables.inner_ratio[layer]) return Q32::from_raw(negative ? -x : x);
    if (layer == 0) {
      // The tail beyond r (Marsaglia 1964): x = -ln(U1) / r, y = -ln(U2), accept if 2y > x^2.
      for (;;) {
        const auto tail_x = static_cast<std::int64_t>((Int128{-log_of_fraction(rng.next() | 1U).raw()} << 32) /
                                                      kTailStartQ32);
        const std::int64_t tail_y = -log_of_fraction(rng.next() | 1U).raw();
        if (Int128{2} * tail_y > (Int128{tail_x} * tail_x >> 32)) {
          const std::int64_t value = kTailStartQ32 + tail_x;
          return Q32::from_raw(negative ? -value : value);
        }
      }
    }
    // The wedge between layer edges: accept if a uniform height lies under the density.
    const std::int64_t f_outer = edge_density_q62(layer);
    const std::int64_t f_inner = edge_density_q62(layer + 1);
    const std::uint64_t height_bits = rng.next() >> 2U;  // uniform in Q62 [0, 1)
    const Int128 y = Int128{f_outer} + ((Int128{f_inner - f_outer} * static_cast<Int128>(height_bits)) >> 62);
    const Int128 half_square = (Int128{x} * x) >> 33;
    if (y < exp_negative(Q32::from_raw(static_cast<std::int64_t>(half_square))).raw()) {
      return Q32::from_raw(negative ? -x : x);
    }
    bits = rng.next();
  }
}

}  // namespace vimu::firmware::ziggurat
