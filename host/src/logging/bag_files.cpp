#include "vimu/host/logging/bag_files.hpp"

#include <filesystem>
#include <stdexcept>

#include "vimu/host/io/line_file.hpp"
#include "vimu/host/logging/mcap_compression.hpp"

namespace vimu::host::logging {
namespace {

namespace fs = std::filesystem;

std::string bag_name(const std::string& directory) {
  std::string name = fs::path(directory).lexically_normal().filename().string();
  if (name.empty() || name == "." || name == "..") name = fs::absolute(directory).lexically_normal().filename().string();
  return name.empty() ? "bag" : name;
}

}  // namespace

std::string bag_path(const BagOptions& options) {
  if (!options.rosbag2.empty()) return (fs::path(options.rosbag2) / (bag_name(options.rosbag2) + "_0.mcap")).string();
  return options.mcap;
}

std::shared_ptr<Ros2Bag> open_bag(const BagOptions& options) {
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
  return std::make_shared<Ros2Bag>(bag_path(options), mcap_compression(options.compression));
}

void finish_bag(const BagOptions& options, const Ros2Bag& bag) {
  if (options.rosbag2.empty()) return;
  io::write_whole_file((fs::path(options.rosbag2) / "metadata.yaml").string(),
                       bag.rosbag2_metadata(fs::path(bag_path(options)).filename().string()));
}

}  // namespace vimu::host::logging
