#pragma once
// Second-order scale-factor nonlinearity k2 (1/(rad/s) or 1/(m/s^2)): the output adds k2 x^2 of
// the sensed value x, the K2 of IEEE Std 1293's accelerometer model (a datasheet's ug/g^2:
// k2 = K2 1e-6 / 9.80665) and the even part of a gyro's scale-factor nonlinearity (a datasheet's
// % of full scale FS, as the largest deviation from the best straight line: k2 = 2 % / 100 / FS).
// Being even, it rectifies vibration into a bias. Either sign; no draws.
#include "term_support.hpp"

namespace vimu::firmware::terms {

struct SecondOrderNonlinearity {
  static constexpr std::uint32_t kSwitch = kNonlinearity;
  static constexpr bool kBias = false;

  static const char* invalid(const AxisErrors& /*in*/, std::uint32_t /*rate_hz*/) { return nullptr; }
  static bool draws_from(const AxisErrors& /*in*/, std::size_t /*slot*/) { return false; }
  static void discretize(const AxisErrors& in, const TermRate& /*rate*/, SecondOrderNonlinearityAxis& out) {
    out.k2 = in.second_order_nonlinearity;
  }
  static void start(const AxisErrors& /*in*/, SecondOrderNonlinearityAxis& /*data*/, const TermContext& /*context*/) {}
  static void step(SecondOrderNonlinearityAxis& data, const TermContext& context, Q32& sum) {
    if (data.k2.raw() != 0) sum += multiply<32>(data.k2, multiply<32>(context.sensed, context.sensed));
  }
};

}  // namespace vimu::firmware::terms
