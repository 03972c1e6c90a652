#include "vimu/host/spline/still_start.hpp"

#include <cmath>
#include <stdexcept>

namespace vimu::host::spline {
namespace {

std::int64_t to_ns(double seconds, const char* what) {
  if (!std::isfinite(seconds) || seconds < 0 || seconds > 1e6) {
    throw std::invalid_argument(std::string("StillStart: the ") + what + " must be 0 .. 1e6 s");
  }
  return static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

}  // namespace

StillStart::StillStart(std::int64_t start_ns, double rest_s, double ramp_s)
    : start_ns_(start_ns), rest_ns_(to_ns(rest_s, "rest")), ramp_ns_(to_ns(ramp_s, "ramp")), added_ns_(rest_ns_ + ramp_ns_ / 2) {
  if (rest_ns_ > 0 && ramp_ns_ == 0) throw std::invalid_argument("StillStart: a rest needs a ramp (a step in speed is a jump)");
}

std::int64_t StillStart::motion_time_ns(std::int64_t time_ns) const {
  const std::int64_t since = time_ns - start_ns_ - rest_ns_;
  if (since <= 0) return start_ns_;
  if (since >= ramp_ns_) return time_ns - added_ns_;
  const double x = static_cast<double>(since) / static_cast<double>(ramp_ns_);
  const double integral = x * x * x * x * (x * x - 3 * x + 2.5);
  return start_ns_ + static_cast<std::int64_t>(std::llround(static_cast<double>(ramp_ns_) * integral));
}

SplineState StillStart::warp(std::int64_t time_ns, const SplineState& s) const {
  const std::int64_t since = time_ns - start_ns_ - rest_ns_;
  if (since >= ramp_ns_) return s;
  double rate = 0, rate_change_per_s = 0;
  if (since > 0) {
    const double x = static_cast<double>(since) / static_cast<double>(ramp_ns_);
    rate = x * x * x * (10 + x * (6 * x - 15));
    rate_change_per_s = 30 * x * x * (x - 1) * (x - 1) / (static_cast<double>(ramp_ns_) * 1e-9);
  }
  SplineState warped = s;
  warped.velocity_m_s = s.velocity_m_s * rate;
  warped.acceleration_m_s2 = s.acceleration_m_s2 * rate * rate + s.velocity_m_s * rate_change_per_s;
  warped.angular_velocity_rad_s = s.angular_velocity_rad_s * rate;
  return warped;
}

}  // namespace vimu::host::spline
