#pragma once
// Temperature coefficient of bias (rad/s/degC or m/s^2/degC): the bias follows the sensor's
// temperature (the emulator's temperature profile) away from its reference. No draws.
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct TemperatureBias {
  static constexpr std::uint32_t kSwitch = kTemperatureBias;
  static constexpr bool kBias = true;

  static const char* invalid(const AxisErrors& /*in*/, std::uint32_t /*rate_hz*/) { return nullptr; }  // either sign
  static bool draws_from(const AxisErrors& /*in*/, std::size_t /*slot*/) { return false; }
  static void discretize(const AxisErrors& in, const TermRate& /*rate*/, TemperatureBiasAxis& out) { out.bias_per_degc = in.bias_per_degc; }
  static void start(const AxisErrors& /*in*/, TemperatureBiasAxis& /*data*/, const TermContext& /*context*/) {}
  static void step(TemperatureBiasAxis& data, const TermContext& context, Q32& sum) {
    sum += multiply<32>(data.bias_per_degc, context.temperature_offset_degc);
  }
};

}  // namespace vimu::firmware::terms
