#pragma once
// `vimu allan --profile-out`: the fitted noise of a six-channel IMU record as a device
// profile that the firmware emulates (a digital twin). Each channel is fitted again with the
// terms the firmware has (host::allan::ModelFitOptions::finite_state_only), and its
// goodness of fit is written at the top of the file and printed.
#include <cstdio>
#include <string>
#include <vector>

#include "allan_input.hpp"
#include "allan_report.hpp"

namespace vimu::tools {

// Throws std::runtime_error when the record is not a six-channel IMU (gyro_x..accel_z, all
// analysed), its rate is not a whole number of Hz, or the file cannot be written.
void write_twin_profile(const std::string& path, const std::string& source, const SeriesInfo& info,
                        const std::vector<ChannelReport>& reports, std::FILE* table_out);

}  // namespace vimu::tools
