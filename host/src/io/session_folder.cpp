#include "vimu/host/io/session_folder.hpp"

#include <filesystem>
#include <regex>
#include <stdexcept>

namespace vimu::host::io {

bool is_session_file(const std::string& name) {
  static const std::regex kSessionFile(R"((frames\.log|(imu|allan|trajectory|truth|noise)[0-9]+\.[a-z0-9]+))");
  return std::regex_match(name, kSessionFile);
}

void prepare_session_folder(const std::string& log_dir, const std::vector<NamedPath>& inputs, bool replace) {
  namespace fs = std::filesystem;
  fs::create_directories(log_dir);
  std::vector<fs::path> earlier;
  for (const fs::directory_entry& entry : fs::directory_iterator(log_dir)) {
    if (entry.is_regular_file() && is_session_file(entry.path().filename().string())) earlier.push_back(entry.path());
  }
  std::string names;
  for (const fs::path& file : earlier) {
    for (const NamedPath& input : inputs) {
      if (same_file(input.path, file.string())) {
        throw std::runtime_error(input.what + " " + input.path + " is the session file " + file.filename().string() + " of --log-dir " +
                                 log_dir + ": a new session would overwrite it; give another --log-dir");
      }
    }
    if (names.size() < 120) names += (names.empty() ? "" : ", ") + file.filename().string();
  }
  if (earlier.empty()) return;
  if (!replace) {
    throw std::runtime_error("--log-dir " + log_dir + " holds an earlier session (" + names +
                             "): give a new folder (the default makes one), or --force to replace that session");
  }
  for (const fs::path& file : earlier) fs::remove(file);
}

}  // namespace vimu::host::io
