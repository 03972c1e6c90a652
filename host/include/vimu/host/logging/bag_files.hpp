#pragma once
// The ROS 2 bag a command writes beside its other outputs: one MCAP file, or a new rosbag2 bag
// directory (DIR/<DIR's name>_0.mcap and the metadata.yaml rosbag2 reads), its chunks
// compressed by one row of mcap_compression.hpp.
#include <memory>
#include <string>

#include "vimu/host/logging/ros2_bag.hpp"

namespace vimu::host::logging {

struct BagOptions {
  std::string mcap;     // one MCAP file
  std::string rosbag2;  // or a rosbag2 directory
  std::string compression = "zstd";
  bool wanted() const { return !mcap.empty() || !rosbag2.empty(); }
};

// The bag the options name, or null for none. Throws std::runtime_error for both an MCAP file
// and a rosbag2 directory, a rosbag2 directory that exists and is not empty (a bag is never
// written into another's), or a file that cannot be created.
std::shared_ptr<Ros2Bag> open_bag(const BagOptions& options);
// After the bag's close(): a rosbag2 directory's metadata.yaml (nothing for one MCAP file).
// Throws naming the file on a write error.
void finish_bag(const BagOptions& options, const Ros2Bag& bag);
// The MCAP file's path.
std::string bag_path(const BagOptions& options);

}  // namespace vimu::host::logging
