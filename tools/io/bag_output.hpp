#pragma once
// The ROS 2 bag a command writes beside its other outputs (synth, host): --mcap FILE (one MCAP
// file) or --rosbag2 DIR (a new rosbag2 bag directory: DIR/<DIR's name>_0.mcap and the
// metadata.yaml rosbag2 reads), chunks compressed by --mcap-compression (io/mcap_compression).
#include <memory>
#include <string>

#include "options/cli.hpp"
#include "vimu/host/logging/ros2_bag.hpp"

namespace vimu::tools {

struct BagOptions {
  std::string mcap;
  std::string rosbag2;
  std::string compression = "zstd";
  bool wanted() const { return !mcap.empty() || !rosbag2.empty(); }
};

// Adds --mcap, --rosbag2 and --mcap-compression; `topics` says what the bag holds (for --help).
void add_bag_options(cli::App& command, BagOptions& options, const std::string& topics);
// The bag the options name, or null for none. Throws for both --mcap and --rosbag2, or a
// --rosbag2 directory that exists and is not empty (a bag is never written into another's).
std::shared_ptr<host::logging::Ros2Bag> open_bag(const BagOptions& options);
// After the bag's close(): a rosbag2 directory's metadata.yaml (nothing for --mcap).
void finish_bag(const BagOptions& options, const host::logging::Ros2Bag& bag);
// The MCAP file's path.
std::string bag_path(const BagOptions& options);

}  // namespace vimu::tools
