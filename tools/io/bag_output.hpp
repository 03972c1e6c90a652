#pragma once
// The options of the ROS 2 bag a command writes beside its other outputs (synth, host): --mcap
// FILE, --rosbag2 DIR and --mcap-compression; the bag itself is host/logging/bag_files.hpp's.
#include <string>

#include "options/cli.hpp"
#include "vimu/host/logging/bag_files.hpp"

namespace vimu::tools {

using host::logging::bag_path;
using host::logging::BagOptions;
using host::logging::finish_bag;
using host::logging::open_bag;

// Adds --mcap, --rosbag2 and --mcap-compression; `topics` says what the bag holds (for --help).
void add_bag_options(cli::App& command, BagOptions& options, const std::string& topics);

}  // namespace vimu::tools
