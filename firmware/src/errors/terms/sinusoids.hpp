#pragma once
// Sinusoids (A, f): A sin(2 pi f t + phase), the phase drawn from the seed: periodic
// disturbances such as a fan, a motor or mains pickup. f below half the output rate.
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct Sinusoids {
  static constexpr std::uint32_t kSwitch = kSinusoids;
  static constexpr bool kBias = false;

  static const char* invalid(const AxisErrors& in, std::uint32_t rate_hz) {
    for (const SinusoidTerm& term : in.sinusoids) {
      if (negative(term.amplitude) || negative(term.frequency_hz)) return kNegative;
      if (term.amplitude.raw() != 0 && at_or_above_nyquist(term.frequency_hz, rate_hz)) {
        return "a sinusoid's frequency must be below half the output rate";
      }
    }
    return nullptr;
  }
  static bool draws_from(const AxisErrors& in, std::size_t slot) {
    for (std::size_t position = 0; position < kMaxSinusoids; ++position) {
      if (slot == sinusoid_slot(position)) return in.sinusoids[position].amplitude.raw() != 0;
    }
    return false;
  }
  static void discretize(const AxisErrors& in, const TermRate& rate, SinusoidsAxis& out) {
    for (std::size_t position = 0; position < kMaxSinusoids; ++position) {
      const SinusoidTerm& term = in.sinusoids[position];
      if (term.amplitude.raw() == 0) continue;
      const std::size_t index = out.count++;
      out.amplitude[index] = term.amplitude;
      out.step[index] = static_cast<std::uint64_t>((static_cast<UInt128>(term.frequency_hz.raw()) << 32) / rate.rate_hz);
      out.position[index] = static_cast<std::uint8_t>(position);
    }
  }
  static void start(const AxisErrors& /*in*/, SinusoidsAxis& data, const TermContext& context) {
    for (std::size_t index = 0; index < data.count; ++index) data.phase[index] = context.stream(sinusoid_slot(data.position[index])).next();
  }
  static void step(SinusoidsAxis& data, const TermContext& /*context*/, Q32& sum) { sum += sample(data); }
  // The sum at this sample, each phase then advanced by one step.
  VIMU_OWN_FRAME static Q32 sample(SinusoidsAxis& data) {
    Q32 total{};
    for (std::size_t index = 0; index < data.count; ++index) {
      const SinCos sine = sin_cos(BinaryAngle{static_cast<std::uint32_t>(data.phase[index] >> 32U)});
      total += multiply<32>(data.amplitude[index], sine.sin);
      data.phase[index] += data.step[index];
    }
    return total;
  }
};

}  // namespace vimu::firmware::terms
