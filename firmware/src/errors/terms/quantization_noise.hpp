#pragma once
// Quantization noise Q (rad or m/s), IEEE Std 952's Q term: white noise of the integrated output,
// so the rate sees (e[k] - e[k-1]) / dt with e white of sigma Q.
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct QuantizationNoise {
  static constexpr std::uint32_t kSwitch = kQuantizationNoise;
  static constexpr bool kBias = false;

  static const char* invalid(const AxisErrors& in, std::uint32_t /*rate_hz*/) {
    return negative(in.quantization_noise) ? kNegative : nullptr;
  }
  static bool draws_from(const AxisErrors& in, std::size_t slot) {
    return slot == static_cast<std::size_t>(NoiseSlot::Quantization) && in.quantization_noise.raw() != 0;
  }
  static void discretize(const AxisErrors& in, const TermRate& /*rate*/, QuantizationNoiseAxis& out) { out.sigma = in.quantization_noise; }
  static void start(const AxisErrors& /*in*/, QuantizationNoiseAxis& data, const TermContext& context) {
    if (data.sigma.raw() != 0) data.previous = draw(context.stream(NoiseSlot::Quantization), data.sigma);
  }
  static void step(QuantizationNoiseAxis& data, const TermContext& context, Q32& sum) {
    if (data.sigma.raw() == 0) return;
    const Q32 error = draw(context.stream(NoiseSlot::Quantization), data.sigma);
    sum += Q32::from_raw(saturate64((Int128{error.raw()} - data.previous.raw()) * context.rate_hz));
    data.previous = error;
  }
};

}  // namespace vimu::firmware::terms
