#pragma once
// White noise of density N (rad/s/sqrt(Hz) or m/s^2/sqrt(Hz)), the angle (velocity) random walk:
// per-sample sigma N sqrt(rate); through the output's moving average over the last L draws when
// the sensor filters (L = 1..4), which shapes the Allan deviation at the shortest times.
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct WhiteNoise {
  static constexpr std::uint32_t kSwitch = kWhiteNoise;
  static constexpr bool kBias = false;

  static const char* invalid(const AxisErrors& in, std::uint32_t /*rate_hz*/) {
    if (negative(in.white_noise_density)) return kNegative;
    if (in.white_filter_samples < 1 || in.white_filter_samples > kMaxOutputFilterSamples) return "the output filter takes 1 to 4 samples";
    return nullptr;
  }
  static bool draws_from(const AxisErrors& /*in*/, std::size_t slot) { return slot == static_cast<std::size_t>(NoiseSlot::White); }
  static void discretize(const AxisErrors& in, const TermRate& rate, WhiteNoiseAxis& out) {
    out.sigma = multiply<32>(in.white_noise_density, rate.sqrt_rate);
    out.filter_samples = in.white_filter_samples < 1 ? 1 : in.white_filter_samples;
  }
  // The filter starts full (as a running sensor's would be).
  static void start(const AxisErrors& /*in*/, WhiteNoiseAxis& data, const TermContext& context) {
    for (std::size_t k = 1; k < data.filter_samples; ++k) data.history[k] = draw(context.stream(NoiseSlot::White), data.sigma);
  }
  // The draw itself, or the mean of the last L draws.
  VIMU_INLINE_ON_PC static void step(WhiteNoiseAxis& data, const TermContext& context, Q32& sum) {
    const Q32 fresh = draw(context.stream(NoiseSlot::White), data.sigma);
    if (data.filter_samples <= 1) {
      sum += fresh;
      return;
    }
    std::array<Q32, kMaxOutputFilterSamples>& history = data.history;
    for (std::size_t k = data.filter_samples - 1; k > 0; --k) history[k] = history[k - 1];
    history[0] = fresh;
    Int128 total = 0;
    for (std::size_t k = 0; k < data.filter_samples; ++k) total += history[k].raw();
    sum += Q32::from_raw(saturate64(divide_rounding_away(total, kFilterDivisors[data.filter_samples])));
  }

 private:
  // The filter's lengths as divisors (1..kMaxOutputFilterSamples).
  static constexpr std::array<UnsignedDivisor, kMaxOutputFilterSamples + 1> kFilterDivisors = [] {
    std::array<UnsignedDivisor, kMaxOutputFilterSamples + 1> table{};
    for (std::size_t k = 1; k < table.size(); ++k) table[k] = UnsignedDivisor{k};
    return table;
  }();
};

}  // namespace vimu::firmware::terms
