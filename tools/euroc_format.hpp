#pragma once
// The EuRoC CSV formats the tools write (host/trajectory/euroc_format.hpp) and the checked
// output files (host/io/line_file.hpp) under the names the commands use.
#include "vimu/host/io/line_file.hpp"
#include "vimu/host/trajectory/euroc_format.hpp"

namespace vimu::tools {

using host::io::write_whole_file;
using host::trajectory::euroc_imu_line;
using host::trajectory::euroc_state_line;
using host::trajectory::GroundTruthRow;
using host::trajectory::kEurocImuHeader;
using host::trajectory::kEurocStateHeader;
using CheckedFile = host::io::LineFile;

}  // namespace vimu::tools
