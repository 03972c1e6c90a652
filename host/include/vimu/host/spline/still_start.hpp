#pragma once
// A start at rest for any motion, as visual-inertial estimators need to initialise: the
// motion's clock stands still for rest_s, then speeds up to real time over ramp_s, so the body
// rests at its first pose, then sets off with continuous acceleration and jerk and joins the
// motion as it was. A time warp tau(t) applied to the motion's state:
//   tau = start                                  for t - start < rest
//   tau = start + ramp * S(x),  x = (t - start - rest) / ramp in [0, 1]  (the ramp)
//   tau = t - rest - ramp / 2                    after it
// with the rate tau' = s(x) = 6x^5 - 15x^4 + 10x^3 (0 to 1 with zero slope and curvature at both
// ends) and S its integral x^6 - 3x^5 + 2.5x^4 (S(1) = 1/2). The warped state: the pose at tau,
// velocity v tau', acceleration a tau'^2 + v tau'', body rate w tau'.
#include <cstdint>

#include "vimu/host/spline/pose_spline.hpp"

namespace vimu::host::spline {

class StillStart {
 public:
  // Throws std::invalid_argument for a negative or non-finite time, or a rest without a ramp.
  StillStart(std::int64_t start_ns, double rest_s, double ramp_s);
  // The motion's time at dataset time t (before start: start).
  std::int64_t motion_time_ns(std::int64_t time_ns) const;
  // The state at dataset time t from the motion's state at motion_time_ns(t).
  SplineState warp(std::int64_t time_ns, const SplineState& at_motion_time) const;
  // How much longer the warped motion takes than the motion: rest + ramp / 2.
  std::int64_t added_ns() const { return added_ns_; }
  bool active() const { return rest_ns_ > 0 || ramp_ns_ > 0; }

 private:
  std::int64_t start_ns_, rest_ns_, ramp_ns_, added_ns_;
};

}  // namespace vimu::host::spline
