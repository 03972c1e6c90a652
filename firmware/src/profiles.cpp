#include "vimu/firmware/profiles.hpp"

namespace vimu::firmware {

const DeviceProfile* find_profile(std::string_view name) {
  for (const auto& profile : kProfiles) {
    if (profile.name == name) return &profile;
  }
  return nullptr;
}

const DeviceProfile* find_profile(std::uint8_t id) {
  for (const auto& profile : kProfiles) {
    if (profile.id == id) return &profile;
  }
  return nullptr;
}

const DeviceProfile& default_profile() { return *find_profile(kDefaultProfileName); }

protocol::DeviceInfo device_info(std::uint8_t profile_id, std::uint16_t output_rate_hz, std::uint16_t gyro_full_scale_dps,
                                 std::uint8_t accel_full_scale_g, std::uint32_t config_hash) {
  protocol::DeviceInfo info;
  info.profile_id = profile_id;
  info.output_rate_hz = output_rate_hz;
  info.gyro_full_scale_dps = gyro_full_scale_dps;
  info.accel_full_scale_g = accel_full_scale_g;
  info.firmware_major = kFirmwareMajor;
  info.firmware_minor = kFirmwareMinor;
  info.config_hash = config_hash;
  return info;
}

protocol::DeviceInfo device_info(const DeviceProfile& profile, std::uint32_t config_hash) {
  return device_info(profile.id, profile.output_rate_hz, profile.gyro_full_scale_dps, profile.accel_full_scale_g, config_hash);
}

}  // namespace vimu::firmware
