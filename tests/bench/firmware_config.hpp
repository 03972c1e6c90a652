#pragma once
// The benchmark configuration: the course profile with every error term switched on.
#include "vimu/firmware/imu_emulator.hpp"

namespace vimu::bench {

inline firmware::ImuConfig everything_on(firmware::MotionKind motion, firmware::Encoding encoding) {
  using firmware::Q32;
  using firmware::Q62;
  firmware::ImuConfig config = firmware::config_from_profile(*firmware::find_profile("course"));
  config.motion = motion;
  config.encoding = encoding;
  config.enabled_terms = firmware::kAllErrorTerms;
  for (firmware::SensorErrors* sensor : {&config.gyro, &config.accel}) {
    for (auto& axis : sensor->axes) {
      axis.bias_instability[0] = {Q32::from_ratio(1, 10000), Q32::from_int(100)};
      axis.turn_on_bias_sigma = Q32::from_ratio(1, 1000);
      axis.bias_per_degc = Q32::from_ratio(1, 100000);
    }
    sensor->scale_factor_ppm = {300, -200, 100};
    sensor->misalignment[0][1] = Q62::from_raw(std::int64_t{1} << 52);
    sensor->misalignment[2][0] = Q62::from_raw(-(std::int64_t{1} << 51));
  }
  config.gyro.g_sensitivity[0][2] = Q62::from_raw(std::int64_t{1} << 50);
  config.temperature = {Q32::from_int(20), Q32::from_int(40), Q32::from_int(600), Q32::from_int(25)};
  config.clock_drift_ppm = Q32::from_int(50);
  return config;
}

}  // namespace vimu::bench
