#pragma once
// Bias random walk K (rad/s^2/sqrt(Hz) or m/s^3/sqrt(Hz)): the bias integrates white noise, a
// step of sigma K sqrt(dt) = K / sqrt(rate) a sample.
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct BiasRandomWalk {
  static constexpr std::uint32_t kSwitch = kBiasRandomWalk;
  static constexpr bool kBias = true;

  static const char* invalid(const AxisErrors& in, std::uint32_t /*rate_hz*/) {
    return negative(in.bias_random_walk_density) ? kNegative : nullptr;
  }
  static bool draws_from(const AxisErrors& /*in*/, std::size_t slot) { return slot == static_cast<std::size_t>(NoiseSlot::RandomWalk); }
  static void discretize(const AxisErrors& in, const TermRate& rate, BiasRandomWalkAxis& out) {
    out.step_sigma = Q32::from_raw(saturate64((Int128{in.bias_random_walk_density.raw()} << 32) / rate.sqrt_rate.raw()));
  }
  static void start(const AxisErrors& /*in*/, BiasRandomWalkAxis& /*data*/, const TermContext& /*context*/) {}
  static void step(BiasRandomWalkAxis& data, const TermContext& context, Q32& sum) {
    Q32& walk = context.bias.random_walk[context.axis];
    walk += draw(context.stream(NoiseSlot::RandomWalk), data.step_sigma);
    sum += walk;
  }
};

}  // namespace vimu::firmware::terms
