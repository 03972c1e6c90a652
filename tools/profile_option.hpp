#pragma once
// The --profile option shared by subcommands: a validated name from the profile table.
#include <string>

#include "options/cli.hpp"

#include "vimu/firmware/profiles.hpp"

namespace vimu::tools {

inline cli::Option* add_profile_option(cli::App& command, std::string& name, const std::string& help) {
  std::string names;
  for (const auto& profile : firmware::kProfiles) {
    if (!names.empty()) names += ", ";
    names += std::string(profile.name);
  }
  return command.add_option("--profile", name, help + " (" + names + ")")->check([](const std::string& value) {
    return firmware::find_profile(value) == nullptr ? "unknown profile '" + value + "'; see vimu dbc --help" : std::string();
  });
}

}  // namespace vimu::tools
