#pragma once
// The noise-free motion at one sample time: what an ideal IMU would measure, and the pose
// when the motion source knows it (for ground-truth files).
#include <array>
#include <cstdint>

#include "vimu/firmware/math/fixed_point.hpp"

namespace vimu::firmware {

struct TruthSample {
  std::int64_t time_ns = 0;                    // true time of the sample
  std::array<Q32, 3> gyro_rad_s{};             // body angular rate
  std::array<Q32, 3> specific_force_m_s2{};    // body specific force, R^T (p'' - g)
  bool has_pose = false;
  std::array<Q32, 3> position_m{};             // world frame
  std::array<Q32, 3> velocity_m_s{};           // world frame
  std::array<Q62, 4> orientation_wxyz{};       // body-to-world unit quaternion
};

// Seconds in Q32 from nanoseconds (exact up to rounding of the last bit).
constexpr Q32 seconds_from_ns(std::int64_t time_ns) {
  return Q32::from_raw(saturate64(round_shift(Int128{time_ns} * (Int128{1} << 32) / 1000, 0) / 1000000));
}

}  // namespace vimu::firmware
