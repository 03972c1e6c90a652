#pragma once
// Device profiles as YAML files (`vimu allan --profile-out`, `--profile-file` of emulate,
// synth and calibrate): a custom device's rate, ranges and full error model per axis, in SI
// units. Loading checks every key and value (unknown keys, negative or non-finite numbers,
// more terms than the emulator holds) and names the file and key; the text puts each value's
// unit and, where given, how it was found beside it. Turning a profile into the emulator's
// fixed-point configuration is the caller's (the firmware is not a host dependency).
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vimu/protocol/error_terms.hpp"

namespace vimu::host::profile {

struct ProfileAxis {
  // The single-valued terms (protocol::single_value rows: N, Q, K, the turn-on bias's sigma and
  // offset, ...), by term; 0 is off.
  std::array<double, protocol::kAxisTerms> values{};
  double& value(protocol::AxisTerm term) { return values[static_cast<std::size_t>(term)]; }
  double value(protocol::AxisTerm term) const { return values[static_cast<std::size_t>(term)]; }
  unsigned output_filter_samples = 1;
  struct GaussMarkov {
    double sigma = 0, time_s = 0;
  };
  std::vector<GaussMarkov> gauss_markov;
  struct Sinusoid {
    double amplitude = 0, frequency_hz = 0;
  };
  std::vector<Sinusoid> sinusoids;
  struct Oscillation {  // narrow-band noise: sigma^2 exp(-|t| / time_s) cos(2 pi frequency_hz t)
    double sigma = 0, frequency_hz = 0, time_s = 0;
  };
  std::vector<Oscillation> oscillations;
  std::map<std::string, std::string> comments;  // key -> comment written beside it
};

struct ProfileSensor {
  double output_lsb = 0;  // the sensor's own resolution; 0: none
  std::array<ProfileAxis, 3> axes{};
  std::string output_lsb_comment;
};

struct ProfileDescription {
  std::string name = "custom";
  std::string description;
  std::uint32_t rate_hz = 200;
  std::uint32_t gyro_full_scale_dps = 2000;
  std::uint32_t accel_full_scale_g = 16;
  double gravity_m_s2 = 9.81;
  std::string gyro_full_scale_comment, accel_full_scale_comment;  // how the ranges were chosen
  ProfileSensor gyro, accel;
  std::vector<std::string> header;  // comment lines at the top
};

// Reads and checks a profile file. Throws std::runtime_error "PATH: KEY: problem" (or "cannot
// open PATH"). Cost: one read of the file.
ProfileDescription load_profile_file(const std::string& path);
// The profile as the YAML text load_profile_file reads (ending in a newline).
std::string profile_text(const ProfileDescription& profile);

// The names of a sensor's axes as profile keys: x, y, z.
inline constexpr const char* kAxisKeys[3] = {"x", "y", "z"};

}  // namespace vimu::host::profile
