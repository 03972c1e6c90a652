#include "vimu/host/clock/clock_aligner.hpp"

#include <cmath>

namespace vimu::host::clock {

std::int64_t MicrosecondUnwrapper::unwrap_ns(std::uint32_t time_us) {
  if (!started_) {
    started_ = true;
    unwrapped_us_ = time_us;
  } else {
    // The step as a signed 32-bit difference: forward across the wrap, or a small step back.
    unwrapped_us_ += static_cast<std::int32_t>(time_us - last_);
  }
  last_ = time_us;
  return unwrapped_us_ * 1000;
}

void ClockAligner::add(std::int64_t sensor_ns, std::int64_t host_ns) {
  if (!started_) {
    started_ = true;
    sensor_origin_ = sensor_ns;
    host_origin_ = host_ns;
    window_start_ = sensor_ns;
  }
  if (sensor_ns - window_start_ >= window_ns_ && current_valid_) {
    minima_[next_] = current_;
    next_ = (next_ + 1) % kWindows;
    if (count_ < kWindows) ++count_;
    current_valid_ = false;
    window_start_ = sensor_ns;
    fit();
  }
  const Minimum pair{static_cast<double>(sensor_ns - sensor_origin_),
                     static_cast<double>(host_ns - host_origin_) - static_cast<double>(sensor_ns - sensor_origin_)};
  if (!current_valid_ || pair.gap < current_.gap) {
    current_ = pair;
    current_valid_ = true;
  }
}

void ClockAligner::fit() {
  if (count_ < 2) return;
  double mean_s = 0, mean_g = 0;
  for (std::size_t i = 0; i < count_; ++i) mean_s += minima_[i].sensor, mean_g += minima_[i].gap;
  mean_s /= static_cast<double>(count_);
  mean_g /= static_cast<double>(count_);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const double ds = minima_[i].sensor - mean_s;
    sxx += ds * ds;
    sxy += ds * (minima_[i].gap - mean_g);
  }
  if (!(sxx > 0)) return;
  rate_ = sxy / sxx;
  intercept_ = mean_g - rate_ * mean_s;
  fitted_ = true;
}

std::int64_t ClockAligner::host_time_ns(std::int64_t sensor_ns) const {
  if (!started_) return sensor_ns;
  const double s = static_cast<double>(sensor_ns - sensor_origin_);
  double gap = 0;
  if (fitted_) {
    gap = intercept_ + rate_ * s;
  } else if (current_valid_ || count_ > 0) {
    gap = count_ > 0 ? minima_[(next_ + kWindows - 1) % kWindows].gap : current_.gap;
  }
  return host_origin_ + static_cast<std::int64_t>(std::llround(s + gap));
}

ClockEstimate ClockAligner::estimate() const {
  ClockEstimate e;
  e.windows = count_;
  if (!fitted_) return e;
  e.valid = true;
  // host = s (1 + rate) + ...: d(sensor)/d(host) = 1 / (1 + rate).
  e.drift_ppm = (1.0 / (1.0 + rate_) - 1.0) * 1e6;
  e.offset_ns = static_cast<double>(host_origin_ - sensor_origin_) + intercept_;
  return e;
}

}  // namespace vimu::host::clock
