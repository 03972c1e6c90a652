#pragma once
// Named device profiles: ranges, rate and noise of a device. The ranges and rate are what a
// receiver learns from INFO; the id is DeviceInfo::profile_id on the wire (0 = custom).
// Noise values and their sources: docs/profiles.md.
#include <cstdint>
#include <string_view>

#include "vimu/firmware/math/fixed_point.hpp"
#include "vimu/firmware/math/trig.hpp"
#include "vimu/protocol/sample.hpp"

namespace vimu::firmware {

inline constexpr std::uint8_t kFirmwareMajor = 0;
inline constexpr std::uint8_t kFirmwareMinor = 2;

struct NoiseSpec {
  Q32 white_noise_density{};       // N: rad/s/sqrt(Hz) (gyro) or m/s^2/sqrt(Hz) (accel)
  Q32 bias_random_walk_density{};  // K: rad/s^2/sqrt(Hz) or m/s^3/sqrt(Hz)
  Q32 bias_instability_sigma{};    // B as a Gauss-Markov sigma: rad/s or m/s^2 (0: none)
  Q32 bias_instability_time_s{};   // its correlation time
  Q32 turn_on_bias_sigma{};        // rad/s or m/s^2
};

struct DeviceProfile {
  std::uint8_t id;
  std::string_view name;
  std::string_view description;
  std::uint16_t output_rate_hz;
  std::uint16_t gyro_full_scale_dps;
  std::uint8_t accel_full_scale_g;
  NoiseSpec gyro;
  NoiseSpec accel;
  // The emulated world's gravity (m/s^2) for this profile: what the host integrates with when
  // the node's INFO names the profile (vimu host), so that emulator and host share one g.
  Q32 world_gravity_m_s2 = Q32::from_ratio(981, 100);
};

namespace profile_units {
// deg/s to rad/s and micro-g to m/s^2, exactly representable ratios where possible.
constexpr Q32 degrees(std::int64_t numerator, std::int64_t denominator) {
  return multiply<32>(Q32::from_ratio(numerator, denominator), Q62::from_raw(kDegreeQ62));
}
constexpr Q32 micro_g(std::int64_t micro_g_value) { return Q32::from_ratio(micro_g_value * 980665, 100000LL * 1000000LL); }
}  // namespace profile_units

inline constexpr DeviceProfile kProfiles[] = {
    {1,
     "course",
     "vio_data_simulation (Allan version) defaults",
     200,
     2000,
     8,
     {Q32::from_ratio(15, 1000), Q32::from_ratio(5, 100000), {}, {}, {}},
     {Q32::from_ratio(19, 1000), Q32::from_ratio(5, 10000), {}, {}, {}}},
    {2,
     "euroc-adis16448",
     "EuRoC MAV ADIS16448 (sensor.yaml)",
     200,
     1000,
     18,
     {Q32::from_ratio(16968, 100000000), Q32::from_ratio(19393, 1000000000), {}, {}, {}},
     {Q32::from_ratio(2, 1000), Q32::from_ratio(3, 1000), {}, {}, {}}},
    {3,
     "icm-42688-p",
     "TDK InvenSense ICM-42688-P, low-noise mode (datasheet noise; no walk given)",
     200,
     2000,
     16,
     {profile_units::degrees(28, 10000), {}, {}, {}, profile_units::degrees(5, 30)},
     {profile_units::micro_g(70), {}, {}, {}, profile_units::micro_g(6667)}},
    {4,
     "bmi088",
     "Bosch BMI088 (datasheet noise; no walk given)",
     200,
     2000,
     24,
     {profile_units::degrees(14, 1000), {}, {}, {}, profile_units::degrees(1, 3)},
     {profile_units::micro_g(175), {}, {}, {}, profile_units::micro_g(6667)}},
};
inline constexpr std::string_view kDefaultProfileName = "course";

// nullptr when no profile has that name / id.
const DeviceProfile* find_profile(std::string_view name);
const DeviceProfile* find_profile(std::uint8_t id);
const DeviceProfile& default_profile();

// The INFO content a device announces: for explicit ranges, or for a profile's.
protocol::DeviceInfo device_info(std::uint8_t profile_id, std::uint16_t output_rate_hz, std::uint16_t gyro_full_scale_dps,
                                 std::uint8_t accel_full_scale_g, std::uint32_t config_hash);
protocol::DeviceInfo device_info(const DeviceProfile& profile, std::uint32_t config_hash);

}  // namespace vimu::firmware
