#pragma once
// Turn-on bias: a constant per run, a known offset plus a draw of sigma from the seed (a real
// sensor's bias differs from one power-up to the next).
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct TurnOnBias {
  static constexpr std::uint32_t kSwitch = kTurnOnBias;
  static constexpr bool kBias = true;

  static const char* invalid(const AxisErrors& in, std::uint32_t /*rate_hz*/) {
    return negative(in.turn_on_bias_sigma) ? kNegative : nullptr;
  }
  static bool draws_from(const AxisErrors& /*in*/, std::size_t slot) { return slot == static_cast<std::size_t>(NoiseSlot::TurnOn); }
  static void discretize(const AxisErrors& /*in*/, const TermRate& /*rate*/, TurnOnBiasAxis& /*out*/) {}
  static void start(const AxisErrors& in, TurnOnBiasAxis& /*data*/, const TermContext& context) {
    context.bias.turn_on[context.axis] = in.turn_on_bias_offset + draw(context.stream(NoiseSlot::TurnOn), in.turn_on_bias_sigma);
  }
  static void step(TurnOnBiasAxis& /*data*/, const TermContext& context, Q32& sum) { sum += context.bias.turn_on[context.axis]; }
};

}  // namespace vimu::firmware::terms
