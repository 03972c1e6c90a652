#include "bag_output.hpp"

namespace vimu::tools {

void add_bag_options(cli::App& command, BagOptions& options, const std::string& topics) {
  command.add_option("--mcap", options.mcap, "also record a ROS 2 bag, one MCAP file: " + topics);
  command.add_option("--rosbag2", options.rosbag2,
                     "... or as a new rosbag2 bag directory (DIR/DIR_0.mcap and its metadata.yaml): the same topics");
  command.add_option("--mcap-compression", options.compression, "the bag's chunk compression: none, lz4 or zstd")
      ->check(cli::IsMember({"none", "lz4", "zstd"}))
      ->capture_default_str();
}

}  // namespace vimu::tools
