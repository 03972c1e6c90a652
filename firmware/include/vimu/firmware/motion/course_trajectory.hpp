#pragma once
// The course trajectory of vio_data_simulation, in fixed point with exact derivatives:
//   position (15 cos Kt + 5, 20 sin Kt + 5, sin 10Kt + 5) m, K = pi / 10 (a lap in 20 s),
//   roll 0.1 cos t, pitch 0.2 sin t, yaw K t (Z-Y-X), gravity (0, 0, -9.81) m/s^2 (ENU);
//   gyro = body rates from the Euler rates, specific force = R^T (p'' - g).
#include <cstdint>

#include "vimu/firmware/motion/truth.hpp"

namespace vimu::firmware {

struct CourseTrajectory {
  // with_pose: also the position, velocity and orientation (has_pose); else only what the IMU measures.
  TruthSample at(std::int64_t time_ns, bool with_pose = true) const {
    TruthSample truth;
    at(time_ns, with_pose, truth);
    return truth;
  }
  // The same into `truth` (every field written: has_pose says whether the pose is there).
  void at(std::int64_t time_ns, bool with_pose, TruthSample& truth) const;
};

}  // namespace vimu::firmware
