#include "vimu/host/io/session_folder.hpp"

#include <filesystem>
#include <stdexcept>
#include <string_view>

namespace vimu::host::io {

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_lower_or_digit(char c) { return is_digit(c) || (c >= 'a' && c <= 'z'); }

}  // namespace

// frames.log, or PREFIX DIGITS "." EXTENSION ([a-z0-9]+) for the per-node files.
bool is_session_file(const std::string& name) {
  if (name == "frames.log") return true;
  for (const std::string_view prefix : {"imu", "allan", "trajectory", "truth", "noise"}) {
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    std::size_t at = prefix.size();
    while (at < name.size() && is_digit(name[at])) ++at;
    if (at == prefix.size() || at + 1 >= name.size() || name[at] != '.') return false;
    for (++at; at < name.size(); ++at) {
      if (!is_lower_or_digit(name[at])) return false;
    }
    return true;
  }
  return false;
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
