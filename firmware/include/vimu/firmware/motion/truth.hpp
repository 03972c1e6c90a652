#pragma once
// The noise-free motion at one sample time: what an ideal IMU would measure, and the pose
// when the motion source knows it (for ground-truth files).
#include <array>
#include <cstdint>

#include "vimu/firmware/math/divide.hpp"
#include "vimu/firmware/math/fixed_point.hpp"

namespace vimu::firmware {

struct TruthSample {
  std::int64_t time_ns = 0;                  // true time of the sample
  std::array<Q32, 3> gyro_rad_s{};           // body angular rate
  std::array<Q32, 3> specific_force_m_s2{};  // body specific force, R^T (p'' - g)
  bool has_pose = false;
  std::array<Q32, 3> position_m{};        // world frame
  std::array<Q32, 3> velocity_m_s{};      // world frame
  std::array<Q62, 4> orientation_wxyz{};  // body-to-world unit quaternion
};

// Seconds in Q32 from nanoseconds: time_ns * 2^32 / 10^9 truncated toward zero. Split at
// whole seconds so that only 64-bit divisions remain (a 32-bit core has no fast 128-bit one):
// t = q 10^9 + r gives t 2^32 / 10^9 = q 2^32 + r 2^32 / 10^9, and both parts share t's sign,
// so truncating the second truncates the sum. |r| 2^32 < 2^62.
constexpr Q32 seconds_from_ns(std::int64_t time_ns) {
  constexpr std::int64_t kNsPerSecond = 1000000000;
  const std::int64_t whole_s = signed_divide_by<kNsPerSecond>(time_ns);
  const std::int64_t rest_ns = time_ns - whole_s * kNsPerSecond;
  const std::int64_t fraction = signed_divide_by<kNsPerSecond>(rest_ns * (std::int64_t{1} << 32));
  return Q32::from_raw(saturate64((Int128{whole_s} << 32) + fraction));
}

}  // namespace vimu::firmware
