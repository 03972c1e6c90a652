#pragma once
// Gauss-Markov bias processes (sigma, tau), the bias instability of a datasheet:
//   z[k+1] = phi z[k] + sqrt(1 - phi^2) w[k],  phi = exp(-dt / tau),  bias = sigma z,
// z kept in Q59 (unit variance), so the decay is exact at any sigma and tau (a Q32 state of the
// bias itself lost it whenever |state| (1 - phi) fell below half an LSB). Each process starts in
// its stationary distribution, so the first hour is no different from the next.
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct GaussMarkov {
  static constexpr std::uint32_t kSwitch = kBiasInstability;
  static constexpr bool kBias = true;

  // A term with both a size and a correlation time: the ones discretized and drawn for.
  static constexpr bool is_active(const GaussMarkovTerm& term) { return term.correlation_time_s.raw() > 0 && term.sigma.raw() != 0; }

  static const char* invalid(const AxisErrors& in, std::uint32_t /*rate_hz*/) {
    std::size_t active = 0;
    for (const GaussMarkovTerm& term : in.bias_instability) active += is_active(term) ? 1U : 0U;
    if (active > kActiveMarkovPerAxis)
      return "more Gauss-Markov terms on one axis than this build holds (VIMU_FIRMWARE_ACTIVE_MARKOV_PER_AXIS)";
    for (const GaussMarkovTerm& term : in.bias_instability) {
      if (negative(term.sigma) || negative(term.correlation_time_s)) return kNegative;
    }
    return nullptr;
  }
  static bool draws_from(const AxisErrors& in, std::size_t slot) {
    const auto first = static_cast<std::size_t>(NoiseSlot::GaussMarkov0);
    return slot >= first && slot < first + kMaxGaussMarkovTerms && is_active(in.bias_instability[slot - first]);
  }
  static void discretize(const AxisErrors& in, const TermRate& rate, GaussMarkovAxis& out) {
    for (std::size_t position = 0; position < kMaxGaussMarkovTerms; ++position) {
      const GaussMarkovTerm& term = in.bias_instability[position];
      if (!is_active(term) || out.count == kActiveMarkovPerAxis) continue;
      const std::size_t index = out.count++;
      const Q62 decay = decay_per_step(rate.rate_hz, term.correlation_time_s);
      out.decay[index] = decay;
      out.drive[index] = stationary_drive(decay);
      out.sigma[index] = term.sigma;
      out.position[index] = static_cast<std::uint8_t>(position);
    }
  }
  static void start(const AxisErrors& /*in*/, GaussMarkovAxis& data, const TermContext& context) {
    for (std::size_t index = 0; index < data.count; ++index) {
      const std::size_t position = data.position[index];
      const std::int64_t unit = unit_draw_q59(context.stream(NoiseSlot::GaussMarkov0, position));
      data.unit_q59[index] = unit;
      context.bias.instability[context.axis][position] =
          Q32::from_raw(saturate64(round_shift(Int128{data.sigma[index].raw()} * unit, kUnitFraction)));
    }
  }
  static void step(GaussMarkovAxis& data, const TermContext& context, Q32& sum) {
    for (std::size_t index = 0; index < data.count; ++index) {
      const std::size_t position = data.position[index];
      const Q32 drive = standard_normal(context.stream(NoiseSlot::GaussMarkov0, position));
      const Q32 value = unit_step(data, index, drive);
      context.bias.instability[context.axis][position] = value;
      sum += value;
    }
  }
  // One step of a unit state, given its drive draw: z = phi z + sqrt(1 - phi^2) w; sigma z.
  VIMU_OWN_FRAME static Q32 unit_step(GaussMarkovAxis& data, std::size_t index, Q32 drive_draw) {
    std::int64_t& unit = data.unit_q59[index];
    const Int128 next = round_shift(Int128{unit} * data.decay[index].raw(), 62) +
                        round_shift(Int128{drive_draw.raw()} * data.drive[index].raw(), 62 + 32 - kUnitFraction);
    unit = clamp_unit_q59(next);
    return Q32::from_raw(saturate64(round_shift(wide_product(data.sigma[index].raw(), unit), kUnitFraction)));
  }
};

}  // namespace vimu::firmware::terms
