#pragma once
// What both consumer programs feed vimu: classic frames encoded here (half of full scale on gyro
// x, 200 Hz), and the scales to read them with until the sensor's INFO frame arrives.
#include <cstdint>

#include "vimu/protocol/classic.hpp"

namespace consumer {

inline vimu::protocol::DeviceInfo scales() {
  vimu::protocol::DeviceInfo info;
  info.output_rate_hz = 200;
  info.gyro_full_scale_dps = 2000;
  info.accel_full_scale_g = 8;
  return info;
}

template <typename Push>
inline void send_samples(std::uint8_t node, std::uint32_t count, Push push) {
  for (std::uint32_t k = 0; k < count; ++k) {
    vimu::protocol::SampleRecord sample;
    sample.counter = k;
    sample.sensor_time_ns = 5'000'000ULL * k;
    sample.gyro_fs_q31[0] = 1 << 30;  // half of full scale
    vimu::protocol::classic::SampleFrames frames;
    vimu::protocol::classic::encode_sample(sample, vimu::protocol::kDefaultBusBaseId, node, frames);
    for (const auto& frame : frames) push(frame, 1'700'000'000'000'000'000LL + 5'000'000LL * k + 200'000);  // 0.2 ms later
  }
}

}  // namespace consumer
