#include "vimu/host/dataset/test_pattern.hpp"

#include <cmath>
#include <limits>

namespace vimu::host::dataset {
namespace {

std::int32_t q31_of(double fraction) {
  const double scaled = std::round(fraction * 2147483648.0);
  if (scaled >= 2147483647.0) return std::numeric_limits<std::int32_t>::max();
  if (scaled <= -2147483648.0) return std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(scaled);
}

}  // namespace

protocol::SampleRecord test_pattern_sample(std::uint64_t index, std::uint32_t rate_hz) {
  protocol::SampleRecord sample;
  sample.counter = static_cast<std::uint32_t>(index);
  sample.sensor_time_ns = index * 1000000000ULL / rate_hz;
  const double t = static_cast<double>(index) / rate_hz;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const double phase = 1.3 * static_cast<double>(axis);
    sample.gyro_fs_q31[axis] = q31_of(0.6 * std::sin(2.0 * M_PI * (0.5 + 0.25 * static_cast<double>(axis)) * t + phase));
    sample.accel_fs_q31[axis] = q31_of(0.4 * std::cos(2.0 * M_PI * (0.3 + 0.1 * static_cast<double>(axis)) * t + phase));
  }
  // Extremes now and then: full-scale values with their saturation flags.
  if (index % 97 == 13) {
    sample.gyro_fs_q31[index % 3] = index % 2 == 0 ? std::numeric_limits<std::int32_t>::max() : std::numeric_limits<std::int32_t>::min();
    sample.status |= protocol::kStatusGyroSaturated;
  }
  if (index % 89 == 7) {
    sample.accel_fs_q31[(index + 1) % 3] =
        index % 2 == 0 ? std::numeric_limits<std::int32_t>::min() : std::numeric_limits<std::int32_t>::max();
    sample.status |= protocol::kStatusAccelSaturated;
  }
  if (index % 50 == 25) sample.status |= protocol::kStatusSyncInSeen;
  if (index % 1000 == 999) sample.status |= protocol::kStatusFault;
  // Temperature sweeps -40..85 degC slowly, in the 1/256 degC steps of the FD encoding.
  const double temperature_degc = 22.5 + 62.5 * std::sin(0.05 * t);
  sample.temperature_degc_q8 = static_cast<std::int16_t>(std::lround(temperature_degc * 256.0));
  return sample;
}

}  // namespace vimu::host::dataset
