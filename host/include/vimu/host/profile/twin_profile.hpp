#pragma once
// `vimu allan --profile-out`: the fitted noise of a six-channel IMU record as a device
// profile that the firmware emulates (a digital twin). Each channel is fitted again with the
// terms the firmware has (host::allan::ModelFitOptions::finite_state_only), and its
// goodness of fit is written at the top of the file and printed. Its ranges are the part's
// (--full-scale) or the smallest common ones that hold 1.5 x the record's largest values: the
// classic CAN wire's 16-bit resolution is full scale / 32768, and a default range far beyond
// the record (16 g for a static record) would add its rounding to the twin's noise.
// Writing the file, and reading --full-scale, is the caller's.
#include <cstdint>
#include <string>
#include <vector>

#include "vimu/host/analysis/noise_report.hpp"
#include "vimu/host/io/record_reader.hpp"
#include "vimu/host/profile/profile_file.hpp"

namespace vimu::host::profile {

// The part's ranges (--full-scale), or 0: chosen from the record's largest values.
struct TwinRanges {
  std::uint32_t gyro_dps = 0;
  std::uint32_t accel_g = 0;
};

struct TwinProfile {
  ProfileDescription profile;
  std::vector<std::string> verdicts;  // per channel, how well its fit follows the record (also in profile.header)
};

// Throws std::runtime_error when the record is not a six-channel IMU (gyro_x..accel_z, all
// analysed), its rate is not a whole number of Hz, or it exceeds the given ranges. Cost: six
// model fits, run on up to six threads.
TwinProfile twin_profile(const std::string& source, const io::SeriesInfo& info, const std::vector<analysis::ChannelReport>& reports,
                         const TwinRanges& ranges);

}  // namespace vimu::host::profile
