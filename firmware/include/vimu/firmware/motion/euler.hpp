#pragma once
// Z-Y-X Euler angles (yaw, then pitch, then roll): R = Rz(yaw) Ry(pitch) Rx(roll) maps body
// to world. Everything from sines and cosines in Q62.
#include <array>

#include "vimu/firmware/math/fixed_point.hpp"
#include "vimu/firmware/math/trig.hpp"

namespace vimu::firmware {

class EulerZyx {
 public:
  static EulerZyx from_angles(BinaryAngle roll, BinaryAngle pitch, BinaryAngle yaw) {
    return EulerZyx(sin_cos(roll), sin_cos(pitch), sin_cos(yaw));
  }
  static EulerZyx from_sin_cos(SinCos roll, SinCos pitch, SinCos yaw) { return EulerZyx(roll, pitch, yaw); }

  // Body angular rate from Euler angle rates:
  //   wx = roll' - yaw' sin(pitch)
  //   wy = pitch' cos(roll) + yaw' sin(roll) cos(pitch)
  //   wz = -pitch' sin(roll) + yaw' cos(roll) cos(pitch)
  std::array<Q32, 3> body_rates(Q32 roll_rate, Q32 pitch_rate, Q32 yaw_rate) const {
    const Q62 sr_cp = multiply_units(roll_.sin, pitch_.cos);
    const Q62 cr_cp = multiply_units(roll_.cos, pitch_.cos);
    return {roll_rate - multiply<32>(yaw_rate, pitch_.sin), multiply<32>(pitch_rate, roll_.cos) + multiply<32>(yaw_rate, sr_cp),
            -multiply<32>(pitch_rate, roll_.sin) + multiply<32>(yaw_rate, cr_cp)};
  }

  // R^T v (world vector into the body frame).
  std::array<Q32, 3> world_to_body(const std::array<Q32, 3>& v) const {
    std::array<Q32, 3> out{};
    for (std::size_t column = 0; column < 3; ++column) {
      const Int128 sum = wide_product(r_[0][column].raw(), v[0].raw()) + wide_product(r_[1][column].raw(), v[1].raw()) +
                         wide_product(r_[2][column].raw(), v[2].raw());
      out[column] = Q32::from_raw(saturate64(round_shift(sum, 62)));
    }
    return out;
  }
  // R v (body vector into the world frame).
  std::array<Q32, 3> body_to_world(const std::array<Q32, 3>& v) const {
    std::array<Q32, 3> out{};
    for (std::size_t row = 0; row < 3; ++row) {
      const Int128 sum =
          Int128{r_[row][0].raw()} * v[0].raw() + Int128{r_[row][1].raw()} * v[1].raw() + Int128{r_[row][2].raw()} * v[2].raw();
      out[row] = Q32::from_raw(saturate64(round_shift(sum, 62)));
    }
    return out;
  }
  const std::array<std::array<Q62, 3>, 3>& matrix() const { return r_; }

 private:
  EulerZyx(SinCos roll, SinCos pitch, SinCos yaw) : roll_(roll), pitch_(pitch), yaw_(yaw) {
    auto m = [](Q62 a, Q62 b) { return multiply_units(a, b); };  // sines, cosines and their products
    const Q62 sr = roll.sin, cr = roll.cos, sp = pitch.sin, cp = pitch.cos, sy = yaw.sin, cy = yaw.cos;
    r_[0] = {m(cy, cp), m(m(cy, sp), sr) - m(sy, cr), m(m(cy, sp), cr) + m(sy, sr)};
    r_[1] = {m(sy, cp), m(m(sy, sp), sr) + m(cy, cr), m(m(sy, sp), cr) - m(cy, sr)};
    r_[2] = {-sp, m(cp, sr), m(cp, cr)};
  }
  SinCos roll_, pitch_, yaw_;
  std::array<std::array<Q62, 3>, 3> r_{};
};

// Quaternion (w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll), from the half angles.
inline std::array<Q62, 4> quaternion_from_half_angles(BinaryAngle half_roll, BinaryAngle half_pitch, BinaryAngle half_yaw) {
  const SinCos r = sin_cos(half_roll), p = sin_cos(half_pitch), y = sin_cos(half_yaw);
  auto m3 = [](Q62 a, Q62 b, Q62 c) { return multiply_units(multiply_units(a, b), c); };
  return {m3(r.cos, p.cos, y.cos) + m3(r.sin, p.sin, y.sin), m3(r.sin, p.cos, y.cos) - m3(r.cos, p.sin, y.sin),
          m3(r.cos, p.sin, y.cos) + m3(r.sin, p.cos, y.sin), m3(r.cos, p.cos, y.sin) - m3(r.sin, p.sin, y.cos)};
}

}  // namespace vimu::firmware
