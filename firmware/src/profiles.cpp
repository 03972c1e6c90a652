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

protocol::DeviceInfo device_info(const DeviceProfile& profile, std::uint32_t config_hash) {
  protocol::DeviceInfo info;
  info.profile_id = profile.id;
  info.output_rate_hz = profile.output_rate_hz;
  info.gyro_full_scale_dps = profile.gyro_full_scale_dps;
  info.accel_full_scale_g = profile.accel_full_scale_g;
  info.firmware_major = kFirmwareMajor;
  info.firmware_minor = kFirmwareMinor;
  info.config_hash = config_hash;
  return info;
}

}  // namespace vimu::firmware
