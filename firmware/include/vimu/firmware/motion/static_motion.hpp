#pragma once
// A motionless IMU: gravity only, at a fixed attitude (for Allan-variance runs).
#include <cstdint>

#include "vimu/firmware/math/fixed_point.hpp"
#include "vimu/firmware/motion/truth.hpp"

namespace vimu::firmware {

struct StaticAttitude {
  Q32 roll_rad{};
  Q32 pitch_rad{};
  Q32 yaw_rad{};
};

inline constexpr Q32 kCourseGravity_m_s2 = Q32::from_ratio(981, 100);

class StaticMotion {
 public:
  constexpr StaticMotion() = default;
  explicit StaticMotion(StaticAttitude attitude, Q32 gravity_m_s2 = kCourseGravity_m_s2) { set(attitude, gravity_m_s2); }
  // The same in place (no temporary object: a microcontroller's configuration stack).
  void set(StaticAttitude attitude, Q32 gravity_m_s2 = kCourseGravity_m_s2);
  const TruthSample& sample() const { return sample_; }  // the same at every time (time_ns 0)

 private:
  TruthSample sample_{};
};

}  // namespace vimu::firmware
