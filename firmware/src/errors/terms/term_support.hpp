#pragma once
// What every per-axis error term's code shares: the interface a term implements, the context
// its calls see, and the fixed-point steps several terms take. Included by the error model's
// source and the term files only.
//
// A term (terms/<term>.hpp) is a struct of static functions, called by static dispatch over
// AxisTermData (error_model.hpp), so a term costs no virtual call and no storage beyond its
// per-axis struct:
//   kSwitch                         the ErrorTerm bit that turns it on (start and step run
//                                   only when it is on; discretize always)
//   kBias                           true: step adds into the sample's reported bias
//   invalid(axis, rate_hz)          why its values cannot be emulated (nullptr: they can)
//   draws_from(axis, slot)          whether it draws from this slot (when on)
//   discretize(axis, rate, data)    its per-sample factors, no draws
//   start(axis, data, context)      its processes in their stationary state (draws)
//   step(data, context, sum)        one sample: adds its value to `sum`
#include <array>
#include <cstddef>
#include <cstdint>

#include "vimu/firmware/errors/error_model.hpp"
#include "vimu/firmware/math/divide.hpp"
#include "vimu/firmware/math/exp_log.hpp"
#include "vimu/firmware/math/gaussian.hpp"
#include "vimu/firmware/math/trig.hpp"

namespace vimu::firmware::terms {

// The output rate, for discretize.
struct TermRate {
  std::uint32_t rate_hz = 1;
  Q32 sqrt_rate{};  // sqrt(rate_hz)
};

// What start and step see beside the term's own data: this axis's random streams (by slot),
// the reported bias, and the sample's inputs (temperature, and the sensed value for a term that
// depends on the signal).
struct TermContext {
  Xoshiro256* pool;                  // the sensor's stream pool
  const std::uint8_t* pool_index;    // slot -> pool (used slots only)
  SensorBiasState& bias;             // the reported bias processes
  std::size_t axis;                  // 0..2
  std::uint32_t rate_hz;             // the output rate
  Q32 temperature_offset_degc = {};  // T - T_reference (step only)
  Q32 sensed = {};                   // the axis's input after the sensor's matrices (step only)

  Xoshiro256& stream(std::size_t slot) const { return pool[pool_index[slot]]; }
  Xoshiro256& stream(NoiseSlot slot, std::size_t offset = 0) const { return stream(static_cast<std::size_t>(slot) + offset); }
};

inline constexpr std::int64_t kOneQ62 = std::int64_t{1} << 62;
inline constexpr unsigned kUnitFraction = 59;  // Gauss-Markov unit states: Q59 (|z| < 16)
inline constexpr std::int64_t kUnitLimitQ59 = INT64_MAX;

// value / divisor (divisor > 0) to the nearest integer, ties away from zero, for |value| <=
// divisor 2^63 (one int64, or the sum of at most `divisor` of them: both uses). In 64 bits when
// nothing can overflow (nearly always), else one 128 / 64 division (its high word is below the
// divisor by that bound).
inline Int128 divide_rounding_away(Int128 value, const UnsignedDivisor& by) {
  const auto divisor = static_cast<std::int64_t>(by.divisor());
  const std::int64_t half = divisor / 2;
  constexpr std::int64_t kMax = INT64_MAX;
  if (value >= -(kMax - half) && value <= kMax - half) {
    const auto v = static_cast<std::int64_t>(value);
    return v >= 0 ? by.signed_quotient(v + half) : -by.signed_quotient(-v + half);
  }
  const bool negative = value < 0;
  const Int128 magnitude = (negative ? -value : value) + half;
  const std::uint64_t quotient =
      divide_128_by_64(static_cast<std::uint64_t>(magnitude >> 64), static_cast<std::uint64_t>(magnitude), by.divisor());
  return negative ? -static_cast<Int128>(quotient) : static_cast<Int128>(quotient);
}

// sqrt(1 - phi^2): the drive of a first-order process with decay phi that keeps it stationary.
inline Q62 stationary_drive(Q62 decay) {
  const Int128 one_minus_decay_squared = Int128{kOneQ62} - ((Int128{decay.raw()} * decay.raw()) >> 62);
  return Q62::from_raw(static_cast<std::int64_t>(isqrt(static_cast<UInt128>(one_minus_decay_squared) << 62)));
}

// A unit state after a step, held within +-kUnitLimitQ59 (symmetric: -INT64_MAX, not INT64_MIN).
[[gnu::always_inline]] constexpr std::int64_t clamp_unit_q59(Int128 next) {
  return next > kUnitLimitQ59 ? kUnitLimitQ59 : next < -kUnitLimitQ59 ? -kUnitLimitQ59 : static_cast<std::int64_t>(next);
}

inline Q32 draw(Xoshiro256& rng, Q32 sigma) { return multiply<32>(sigma, standard_normal(rng)); }

// A standard normal draw as a Q59 unit value.
inline std::int64_t unit_draw_q59(Xoshiro256& rng) { return standard_normal(rng).raw() * (std::int64_t{1} << (kUnitFraction - 32)); }

constexpr bool negative(Q32 value) { return value.raw() < 0; }

// Whether a frequency is at or above half the output rate (a sampled sine would alias).
constexpr bool at_or_above_nyquist(Q32 frequency_hz, std::uint32_t rate_hz) {
  return 2 * static_cast<Int128>(frequency_hz.raw()) >= Int128{rate_hz} << 32;
}

inline constexpr const char* kNegative = "noise parameters must not be negative";

}  // namespace vimu::firmware::terms
