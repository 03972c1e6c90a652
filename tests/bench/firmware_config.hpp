#pragma once
// The benchmark configuration: the course profile with every error term switched on (the same
// as the boards' errors=all, so that x86 and the Cortex-M image are measured on one workload):
// frames only, no truth pose (as the boards and `vimu emulate` without --truth).
#include "vimu/boards/board_settings.hpp"
#include "vimu/firmware/imu_emulator.hpp"

namespace vimu::bench {

inline firmware::ImuConfig everything_on(firmware::MotionKind motion, firmware::Encoding encoding) {
  firmware::ImuConfig config = firmware::config_from_profile(*firmware::find_profile("course"));
  config.motion = motion;
  config.encoding = encoding;
  boards::add_every_error_term(config);
  config.truth_pose = false;
  return config;
}

}  // namespace vimu::bench
