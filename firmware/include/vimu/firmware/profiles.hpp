#pragma once
// Named device profiles: what a receiver learns from INFO (ranges, rate) plus the name a
// user types. The id is the wire value of DeviceInfo::profile_id (0 = custom).
#include <cstdint>
#include <string_view>

#include "vimu/protocol/sample.hpp"

namespace vimu::firmware {

inline constexpr std::uint8_t kFirmwareMajor = 0;
inline constexpr std::uint8_t kFirmwareMinor = 1;

struct DeviceProfile {
  std::uint8_t id;
  std::string_view name;
  std::string_view description;
  std::uint16_t output_rate_hz;
  std::uint16_t gyro_full_scale_dps;
  std::uint8_t accel_full_scale_g;
};

inline constexpr DeviceProfile kProfiles[] = {
    {1, "course", "vio_data_simulation (Allan version) defaults", 200, 2000, 8},
    {2, "euroc-adis16448", "EuRoC MAV ADIS16448 (sensor.yaml)", 200, 1000, 18},
    {3, "icm-42688-p", "TDK InvenSense ICM-42688-P, low-noise mode", 200, 2000, 16},
    {4, "bmi088", "Bosch BMI088", 200, 2000, 24},
};
inline constexpr std::string_view kDefaultProfileName = "course";

// nullptr when no profile has that name / id.
const DeviceProfile* find_profile(std::string_view name);
const DeviceProfile* find_profile(std::uint8_t id);
const DeviceProfile& default_profile();

// The INFO content a device running `profile` announces.
protocol::DeviceInfo device_info(const DeviceProfile& profile, std::uint32_t config_hash);

}  // namespace vimu::firmware
