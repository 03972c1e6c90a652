#pragma once
// `vimu allan --profile-out`: the fitted noise of a six-channel IMU record as a device
// profile that the firmware emulates (a digital twin). Each channel is fitted again with the
// terms the firmware has (host::allan::ModelFitOptions::finite_state_only), and its
// goodness of fit is written at the top of the file and printed. Its ranges are the part's
// (--full-scale) or the smallest common ones that hold 1.5 x the record's largest values: the
// classic CAN wire's 16-bit resolution is full scale / 32768, and a default range far beyond
// the record (16 g for a static record) would add its rounding to the twin's noise.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "vimu/host/io/record_reader.hpp"
#include "allan_report.hpp"

namespace vimu::tools {

// The part's ranges (--full-scale), or 0: chosen from the record's largest values.
struct TwinRanges {
  std::uint32_t gyro_dps = 0;
  std::uint32_t accel_g = 0;
};
// "DPS,G" (e.g. "300,18": whole numbers, 1-65535 deg/s and 1-255 g). Throws
// std::runtime_error naming the problem.
TwinRanges parse_full_scale(const std::string& text);

// Throws std::runtime_error when the record is not a six-channel IMU (gyro_x..accel_z, all
// analysed), its rate is not a whole number of Hz, it exceeds the given ranges, or the file
// cannot be written.
void write_twin_profile(const std::string& path, const std::string& source, const host::io::SeriesInfo& info,
                        const std::vector<host::analysis::ChannelReport>& reports, const TwinRanges& ranges, std::FILE* table_out);

}  // namespace vimu::tools
