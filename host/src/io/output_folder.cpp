#include "vimu/host/io/output_folder.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace vimu::host::io {
namespace {

// Whether `path` lies inside `folder` (both made absolute and normal; links resolved).
bool inside(const std::filesystem::path& path, const std::filesystem::path& folder) {
  std::error_code error;
  const std::filesystem::path a = std::filesystem::weakly_canonical(path, error);
  const std::filesystem::path b = std::filesystem::weakly_canonical(folder, error);
  const auto mismatch = std::mismatch(b.begin(), b.end(), a.begin(), a.end());
  return mismatch.first == b.end();
}

}  // namespace

void prepare_output_folder(const std::string& option, const std::string& folder, const std::string& marker,
                           const std::vector<NamedPath>& inputs, bool replace) {
  namespace fs = std::filesystem;
  if (!fs::exists(folder)) return;
  if (!fs::is_directory(folder)) throw std::runtime_error(option + " " + folder + " exists and is not a folder");
  std::string names;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    if (names.size() < 100) names += (names.empty() ? "" : ", ") + entry.path().filename().string();
  }
  if (names.empty()) return;
  if (!replace) {
    throw std::runtime_error(option + " " + folder + " is not empty (" + names + "): an earlier run's files would mix with this " +
                             "one's; give a new folder, or --force to replace it");
  }
  if (!fs::exists(fs::path(folder) / marker)) {
    throw std::runtime_error("--force replaces a folder this command wrote (one holding " + marker + "); " + folder +
                             " holds none: left untouched");
  }
  for (const NamedPath& input : inputs) {
    if (!input.path.empty() && input.path != "-" && inside(input.path, folder)) {
      throw std::runtime_error(input.what + " " + input.path + " is inside " + option + " " + folder +
                               ": replacing the folder would destroy it; give another folder");
    }
  }
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) fs::remove_all(entry.path());
}

}  // namespace vimu::host::io
