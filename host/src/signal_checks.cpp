#include "vimu/host/signal_checks.hpp"

#include <cmath>

namespace vimu::host {

void SignalChecks::add(const ImuSample& sample) {
  const std::array<double, 6> value = {sample.gyro_rad_s.x(), sample.gyro_rad_s.y(), sample.gyro_rad_s.z(),
                                       sample.accel_m_s2.x(), sample.accel_m_s2.y(), sample.accel_m_s2.z()};
  const bool late = sample.receive_time_ns - sample.host_time_ns > options_.late_ns;
  if (late) {
    ++counts_.late_samples;
    if (!late_) ++counts_.late_episodes;
  }
  late_ = late;
  for (std::size_t axis = 0; axis < 6; ++axis) {
    if (seen_ >= 1 && value[axis] == previous_[axis]) ++counts_.repeats[axis];
    if (seen_ >= 2) {
      // The previous sample is a spike when it left both neighbours, in opposite directions,
      // by more than the factor times the typical step (learned over the first samples).
      const double into = previous_[axis] - before_previous_[axis];
      const double out = value[axis] - previous_[axis];
      const double limit = options_.spike_factor * mean_step_[axis];
      if (seen_ > 50 && std::fabs(into) > limit && std::fabs(out) > limit && (into > 0) != (out > 0)) {
        ++counts_.spikes[axis];
      }
    }
    if (seen_ >= 1) {
      const double step = std::fabs(value[axis] - previous_[axis]);
      // Running mean, its weight fading over about 1000 samples; spikes barely move it.
      const double weight = seen_ < 1000 ? 1.0 / static_cast<double>(seen_) : 1e-3;
      mean_step_[axis] += weight * (std::fmin(step, 4 * mean_step_[axis] + (seen_ < 50 ? step : 0)) - mean_step_[axis]);
    }
    before_previous_[axis] = previous_[axis];
    previous_[axis] = value[axis];
  }
  ++seen_;
}

}  // namespace vimu::host
