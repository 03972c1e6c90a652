#include "bag_output.hpp"

#include <filesystem>
#include <stdexcept>

#include "../euroc_format.hpp"
#include "mcap_compression.hpp"

namespace vimu::tools {
namespace {

namespace fs = std::filesystem;

std::string bag_name(const std::string& directory) {
  std::string name = fs::path(directory).lexically_normal().filename().string();
  if (name.empty() || name == "." || name == "..") name = fs::absolute(directory).lexically_normal().filename().string();
  return name.empty() ? "bag" : name;
}

}  // namespace

void add_bag_options(cli::App& command, BagOptions& options, const std::string& topics) {
  command.add_option("--mcap", options.mcap, "also record a ROS 2 bag, one MCAP file: " + topics);
  command.add_option("--rosbag2", options.rosbag2,
                     "... or as a new rosbag2 bag directory (DIR/DIR_0.mcap and its metadata.yaml): the same topics");
  command.add_option("--mcap-compression", options.compression, "the bag's chunk compression: none, lz4 or zstd")
      ->check(cli::IsMember({"none", "lz4", "zstd"}))
      ->capture_default_str();
}

std::string bag_path(const BagOptions& options) {
  if (!options.rosbag2.empty()) return (fs::path(options.rosbag2) / (bag_name(options.rosbag2) + "_0.mcap")).string();
  return options.mcap;
}

std::shared_ptr<host::logging::Ros2Bag> open_bag(const BagOptions& options) {
  if (!options.wanted()) return nullptr;
  if (!options.mcap.empty() && !options.rosbag2.empty()) throw std::runtime_error("give --mcap FILE or --rosbag2 DIR, not both");
  if (!options.rosbag2.empty()) {
    std::error_code error;
    if (fs::exists(options.rosbag2, error) && !(fs::is_directory(options.rosbag2, error) && fs::is_empty(options.rosbag2, error))) {
      throw std::runtime_error("--rosbag2 " + options.rosbag2 + ": exists; a bag directory is written new (choose another name)");
    }
    fs::create_directories(options.rosbag2, error);
    if (error) throw std::runtime_error("cannot create " + options.rosbag2 + ": " + error.message());
  }
  return std::make_shared<host::logging::Ros2Bag>(bag_path(options), mcap_compression(options.compression));
}

void finish_bag(const BagOptions& options, const host::logging::Ros2Bag& bag) {
  if (options.rosbag2.empty()) return;
  write_whole_file((fs::path(options.rosbag2) / "metadata.yaml").string(),
                   bag.rosbag2_metadata(fs::path(bag_path(options)).filename().string()));
}

}  // namespace vimu::tools
