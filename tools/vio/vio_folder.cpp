#include "vio/vio_folder.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "euroc_format.hpp"
#include "fixed_point_convert.hpp"

namespace vimu::tools {
namespace {

using host::vio::ImuNoise;

constexpr double kPi = 3.14159265358979323846;
constexpr double kStandardGravity_m_s2 = 9.80665;

// The bias terms of a sensor a random walk does not represent, for the random walk's note.
std::string other_bias_terms(const firmware::SensorErrors& sensor, const char* unit) {
  double instability = 0, instability_time_s = 0, turn_on = 0, sinusoid = 0;
  for (const firmware::AxisErrors& a : sensor.axes) {
    for (const auto& term : a.bias_instability) {
      if (from_q32(term.sigma) > instability) {
        instability = from_q32(term.sigma);
        instability_time_s = from_q32(term.correlation_time_s);
      }
    }
    turn_on = std::max(turn_on, from_q32(a.turn_on_bias_sigma));
    for (const auto& term : a.sinusoids) sinusoid = std::max(sinusoid, from_q32(term.amplitude));
  }
  std::string text;
  if (instability > 0)
    text += fmt::format("; bias instability {:.3g} {} (Gauss-Markov, tau {:.3g} s)", instability, unit, instability_time_s);
  if (turn_on > 0) text += fmt::format("; turn-on bias sigma {:.3g} {}", turn_on, unit);
  if (sinusoid > 0) text += fmt::format("; sinusoids up to {:.3g} {}", sinusoid, unit);
  return text;
}

}  // namespace

ImuNoise profile_noise(const firmware::ImuConfig& config, bool noise_off) {
  ImuNoise n;
  n.rate_hz = config.rate_hz;
  if (noise_off) {
    const double gyro_lsb = config.gyro_full_scale_dps * kPi / 180 * 0x1.0p-31,
                 accel_lsb = config.accel_full_scale_g * kStandardGravity_m_s2 * 0x1.0p-31;
    const double rounding = 1 / std::sqrt(12 * n.rate_hz);
    n.gyro_noise_density = {gyro_lsb * rounding, "noise off: the 32-bit output's rounding"};
    n.accel_noise_density = {accel_lsb * rounding, "noise off: the 32-bit output's rounding"};
    n.gyro_random_walk = {n.gyro_noise_density.value * 1e-6, "noise off: no bias drift (a floor: VIOs need a positive value)"};
    n.accel_random_walk = {n.accel_noise_density.value * 1e-6, "noise off: no bias drift (a floor: VIOs need a positive value)"};
  } else {
    for (std::size_t axis = 0; axis < 3; ++axis) {
      n.gyro_noise_density_axes[axis] = from_q32(config.gyro.axes[axis].white_noise_density);
      n.gyro_random_walk_axes[axis] = from_q32(config.gyro.axes[axis].bias_random_walk_density);
      n.accel_noise_density_axes[axis] = from_q32(config.accel.axes[axis].white_noise_density);
      n.accel_random_walk_axes[axis] = from_q32(config.accel.axes[axis].bias_random_walk_density);
    }
    // One value per sensor: the largest axis. An axis whose model has none of a term (a twin's
    // axis fitted without a random walk) takes that value too where estimators take axes: a zero
    // would tell them the bias is constant, and leave their bias states without noise.
    auto largest = [](std::array<double, 3>& a) {
      const double top = std::max({a[0], a[1], a[2]});
      for (double& v : a) v = v > 0 ? v : top;
      return top;
    };
    n.gyro_noise_density = {largest(n.gyro_noise_density_axes), "the profile's white noise N (largest axis)"};
    n.accel_noise_density = {largest(n.accel_noise_density_axes), "the profile's white noise N (largest axis)"};
    n.gyro_random_walk = {largest(n.gyro_random_walk_axes), "the profile's bias random walk K" + other_bias_terms(config.gyro, "rad/s")};
    n.accel_random_walk = {largest(n.accel_random_walk_axes), "the profile's bias random walk K" + other_bias_terms(config.accel, "m/s^2")};
    return n;
  }
  n.gyro_noise_density_axes.fill(n.gyro_noise_density.value);
  n.accel_noise_density_axes.fill(n.accel_noise_density.value);
  n.gyro_random_walk_axes.fill(n.gyro_random_walk.value);
  n.accel_random_walk_axes.fill(n.accel_random_walk.value);
  return n;
}

}  // namespace vimu::tools
