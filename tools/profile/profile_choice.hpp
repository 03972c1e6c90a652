#pragma once
// The device a subcommand emulates: a built-in profile by name (--profile) or a profile file
// (--profile-file, e.g. a digital twin from `vimu allan --profile-out`). One place for the
// options and for turning either into the emulator's configuration.
#include <optional>
#include <string>

#include "options/cli.hpp"

#include "profile/profile_config.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/firmware/profiles.hpp"

namespace vimu::tools {

struct ChosenProfile {
  firmware::ImuConfig config;                             // the profile's rate, ranges, gravity and errors
  std::string name;                                       // for reports
  std::optional<host::profile::ProfileDescription> file;  // when from a file
};

// Throws std::runtime_error naming the unknown profile, or the file and key at fault.
inline ChosenProfile choose_profile(const std::string& name, const std::string& file) {
  ChosenProfile chosen;
  if (!file.empty()) {
    chosen.file = host::profile::load_profile_file(file);
    chosen.config = config_from_profile_file(*chosen.file, file);
    chosen.name = chosen.file->name + " (" + file + ")";
    return chosen;
  }
  const firmware::DeviceProfile* profile = firmware::find_profile(name);
  if (profile == nullptr) throw std::runtime_error("unknown profile '" + name + "'");
  chosen.config = firmware::config_from_profile(*profile);
  chosen.name = std::string(profile->name);
  return chosen;
}

// --profile-file, exclusive with the command's --profile option.
inline cli::Option* add_profile_file_option(cli::App& command, std::string& path, cli::Option* profile_option) {
  return command
      .add_option("--profile-file", path,
                  "a device profile YAML (e.g. from vimu allan --profile-out): rate, ranges and the full error model")
      ->check(cli::ExistingFile)
      ->excludes(profile_option);
}

}  // namespace vimu::tools
