#pragma once
// Device profile files on the command line: a profile (host/profile) as the emulator's
// fixed-point configuration, the file writers, and --full-scale of `allan --profile-out`.
#include <cstdio>
#include <string>
#include <vector>

#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/host/profile/profile_file.hpp"
#include "vimu/host/profile/twin_profile.hpp"

namespace vimu::tools {

// The emulator's configuration for this profile (profile id 0: custom). Throws
// std::runtime_error "PATH: KEY: problem" naming a value the firmware's Q32.32 cannot hold to
// 1 %, a frequency not below half the rate, or the error model's own refusal.
firmware::ImuConfig config_from_profile_file(const host::profile::ProfileDescription& profile, const std::string& path);

// Throws std::runtime_error "cannot write PATH: REASON"; the user's file is left as it was.
void write_profile_file(const std::string& path, const host::profile::ProfileDescription& profile);

// "DPS,G" (e.g. "300,18": whole numbers, 1-65535 deg/s and 1-255 g). Throws
// std::runtime_error naming the problem.
host::profile::TwinRanges parse_full_scale(const std::string& text);

// The twin of an analysed record written to `path`, its fits' verdicts printed to table_out
// (unless null). Throws as host::profile::twin_profile does, or when the file cannot be written.
void write_twin_profile(const std::string& path, const std::string& source, const host::io::SeriesInfo& info,
                        const std::vector<host::analysis::ChannelReport>& reports, const host::profile::TwinRanges& ranges,
                        std::FILE* table_out);

}  // namespace vimu::tools
