#pragma once
// Oscillations (sigma, f, tau): narrow-band noise, a vibration mode of finite bandwidth:
//   z[k+1] = phi e^(i 2 pi f dt) z[k] + sqrt(1 - phi^2) (w1 + i w2),  output sigma Re z,
// so its autocovariance is sigma^2 phi^|k| cos(2 pi f k dt): a Gauss-Markov process turning at
// f (unit states in Q59, as gauss_markov.hpp), bandwidth 1 / (pi tau) Hz. Two draws a step.
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct Oscillations {
  static constexpr std::uint32_t kSwitch = kOscillations;
  static constexpr bool kBias = false;

  static constexpr bool is_active(const OscillationTerm& term) { return term.correlation_time_s.raw() > 0 && term.sigma.raw() != 0; }

  static const char* invalid(const AxisErrors& in, std::uint32_t rate_hz) {
    for (const OscillationTerm& term : in.oscillations) {
      if (negative(term.sigma) || negative(term.frequency_hz) || negative(term.correlation_time_s)) return kNegative;
      if (term.sigma.raw() != 0 && term.correlation_time_s.raw() == 0) return "an oscillation needs a correlation time";
      if (term.sigma.raw() != 0 && at_or_above_nyquist(term.frequency_hz, rate_hz)) {
        return "an oscillation's frequency must be below half the output rate";
      }
    }
    return nullptr;
  }
  static bool draws_from(const AxisErrors& in, std::size_t slot) {
    const auto first = static_cast<std::size_t>(NoiseSlot::Oscillation0);
    return slot >= first && slot < first + kMaxOscillations && is_active(in.oscillations[slot - first]);
  }
  static void discretize(const AxisErrors& in, const TermRate& rate, OscillationsAxis& out) {
    for (std::size_t position = 0; position < kMaxOscillations; ++position) {
      const OscillationTerm& term = in.oscillations[position];
      if (!is_active(term)) continue;
      const std::size_t index = out.count++;
      const Q62 decay = decay_per_step(rate.rate_hz, term.correlation_time_s);
      const auto turn = static_cast<std::uint32_t>((static_cast<UInt128>(term.frequency_hz.raw()) << 32) / rate.rate_hz >> 32);
      const SinCos rotation = sin_cos(BinaryAngle{turn});
      out.cos[index] = Q62::from_raw(static_cast<std::int64_t>(round_shift(Int128{decay.raw()} * rotation.cos.raw(), 62)));
      out.sin[index] = Q62::from_raw(static_cast<std::int64_t>(round_shift(Int128{decay.raw()} * rotation.sin.raw(), 62)));
      out.drive[index] = stationary_drive(decay);
      out.sigma[index] = term.sigma;
      out.position[index] = static_cast<std::uint8_t>(position);
    }
  }
  static void start(const AxisErrors& /*in*/, OscillationsAxis& data, const TermContext& context) {
    for (std::size_t index = 0; index < data.count; ++index) {
      Xoshiro256& rng = context.stream(NoiseSlot::Oscillation0, data.position[index]);
      data.unit_q59[index][0] = unit_draw_q59(rng);
      data.unit_q59[index][1] = unit_draw_q59(rng);
    }
  }
  // The oscillations' sum at this sample, each state then turned and decayed by one step.
  VIMU_INLINE_ON_PC static void step(OscillationsAxis& data, const TermContext& context, Q32& sum) {
    Q32 total{};
    for (std::size_t index = 0; index < data.count; ++index) {
      Xoshiro256& rng = context.stream(NoiseSlot::Oscillation0, data.position[index]);
      const Q32 w_re = standard_normal(rng);
      const Q32 w_im = standard_normal(rng);
      total += unit_step(data, index, w_re, w_im);
    }
    sum += total;
  }
  // One step of a complex state given its two drive draws; its output sigma Re z.
  VIMU_OWN_FRAME static Q32 unit_step(OscillationsAxis& data, std::size_t index, Q32 drive_re, Q32 drive_im) {
    std::array<std::int64_t, 2>& unit = data.unit_q59[index];
    const Int128 c = data.cos[index].raw(), s = data.sin[index].raw();
    const Int128 drive = data.drive[index].raw();
    const Int128 w_re = drive_re.raw(), w_im = drive_im.raw();
    const Int128 re = round_shift(c * unit[0] - s * unit[1], 62) + round_shift(w_re * drive, 62 + 32 - kUnitFraction);
    const Int128 im = round_shift(s * unit[0] + c * unit[1], 62) + round_shift(w_im * drive, 62 + 32 - kUnitFraction);
    unit[0] = clamp_unit_q59(re);
    unit[1] = clamp_unit_q59(im);
    return Q32::from_raw(saturate64(round_shift(Int128{data.sigma[index].raw()} * unit[0], kUnitFraction)));
  }
};

}  // namespace vimu::firmware::terms
