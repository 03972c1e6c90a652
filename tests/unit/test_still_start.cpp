// The still start's time warp against numerical derivatives of the warped motion.
#include <cmath>

#include <gtest/gtest.h>

#include "vimu/host/spline/still_start.hpp"

namespace vimu {
namespace {

using host::spline::SplineState;
using host::spline::StillStart;

// A motion with closed-form derivatives: p = (sin t, t^2, 0.3 t^3), a yaw rate of cos t.
SplineState motion(std::int64_t time_ns) {
  const double t = static_cast<double>(time_ns) * 1e-9;
  SplineState s;
  s.position_m = Eigen::Vector3d(std::sin(t), t * t, 0.3 * t * t * t);
  s.velocity_m_s = Eigen::Vector3d(std::cos(t), 2 * t, 0.9 * t * t);
  s.acceleration_m_s2 = Eigen::Vector3d(-std::sin(t), 2, 1.8 * t);
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(std::sin(t), Eigen::Vector3d::UnitZ()));
  s.angular_velocity_rad_s = Eigen::Vector3d(0, 0, std::cos(t));
  return s;
}

TEST(StillStart, RestsThenRampsSmoothlyIntoTheMotion) {
  const std::int64_t start = 1'000'000'000;
  const StillStart warp(start, 2.0, 1.5);
  EXPECT_EQ(warp.added_ns(), 2'750'000'000);
  auto at = [&](std::int64_t t) { return warp.warp(t, motion(warp.motion_time_ns(t))); };
  // At rest: the first pose, no motion.
  for (const std::int64_t t : {start - 5, start, start + 1'000'000'000, start + 2'000'000'000}) {
    const SplineState s = at(t);
    EXPECT_EQ(s.position_m, motion(start).position_m);
    EXPECT_EQ(s.velocity_m_s.norm(), 0);
    EXPECT_EQ(s.acceleration_m_s2.norm(), 0);
    EXPECT_EQ(s.angular_velocity_rad_s.norm(), 0);
  }
  // After the ramp: the motion, later by rest + ramp / 2.
  const std::int64_t after = start + 4'000'000'000;
  EXPECT_EQ(warp.motion_time_ns(after), after - 2'750'000'000);
  EXPECT_EQ(at(after).velocity_m_s, motion(after - 2'750'000'000).velocity_m_s);
  // Through the ramp: the velocity, acceleration and body rate are the numerical derivatives of
  // the position, velocity and orientation (central differences, h = 1 ms: errors of h^2 p''' / 6
  // and of the motion time rounded to 1 ns, both under 1e-5; a missing term would be ~1).
  const std::int64_t h = 1'000'000;
  double worst_v = 0, worst_a = 0, worst_w = 0, worst_jump = 0;
  for (std::int64_t t = start + 1'900'000'000; t <= start + 3'600'000'000; t += 7'000'000) {
    const SplineState s = at(t), before = at(t - h), next = at(t + h);
    const double dt = 2e-9 * static_cast<double>(h);
    worst_v = std::max(worst_v, ((next.position_m - before.position_m) / dt - s.velocity_m_s).norm());
    worst_a = std::max(worst_a, ((next.velocity_m_s - before.velocity_m_s) / dt - s.acceleration_m_s2).norm());
    const Eigen::AngleAxisd turn(before.orientation.conjugate() * next.orientation);
    worst_w = std::max(worst_w, (turn.angle() * turn.axis() / dt - s.angular_velocity_rad_s).norm());
    worst_jump = std::max(worst_jump, (next.acceleration_m_s2 - s.acceleration_m_s2).norm());
  }
  EXPECT_LT(worst_v, 1e-4);
  EXPECT_LT(worst_a, 1e-4);
  EXPECT_LT(worst_w, 1e-4);
  EXPECT_LT(worst_jump, 1e-2);  // continuous acceleration: no step at either end of the ramp
  EXPECT_THROW(StillStart(0, -1, 1), std::invalid_argument);
  EXPECT_THROW(StillStart(0, 1, 0), std::invalid_argument);
  EXPECT_FALSE(StillStart(0, 0, 0).active());
}

}  // namespace
}  // namespace vimu
