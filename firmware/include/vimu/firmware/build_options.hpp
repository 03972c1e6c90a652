#pragma once
// What this build holds beyond the serial and CAN FD stream. The Cortex-M image sends CAN FD
// frames over its UART and no truth, so it leaves out classic CAN framing (the encoder, the CRC-8
// table, the 16-bit output stage: 1.1 KB of flash) and the course's truth pose (position,
// velocity, orientation: 0.9 KB). A build without one refuses a configuration that asks for it
// (ConfigError::NotInThisBuild, error_detail() names it).
#ifndef VIMU_FIRMWARE_CLASSIC_CAN
#define VIMU_FIRMWARE_CLASSIC_CAN 1
#endif
#ifndef VIMU_FIRMWARE_TRUTH_POSE
#define VIMU_FIRMWARE_TRUTH_POSE 1
#endif
namespace vimu::firmware {

inline constexpr bool kClassicCan = VIMU_FIRMWARE_CLASSIC_CAN != 0;
inline constexpr bool kTruthPose = VIMU_FIRMWARE_TRUTH_POSE != 0;

}  // namespace vimu::firmware
