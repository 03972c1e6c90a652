#pragma once
// synth --compare-imu: the spline's noise-free gyro against a real IMU on the same trajectory
// (a EuRoC imu0 CSV), printed and in the report; with --sweep-knot-spacing for several fits.
#include <nlohmann/json.hpp>

#include "synth_motion.hpp"

namespace vimu::tools {

// Throws for --course (no trajectory) or an IMU file with no sample inside the trajectory.
void compare_with_real_imu(const SynthSettings& settings, const SynthMotion& motion, nlohmann::ordered_json& report);

}  // namespace vimu::tools
