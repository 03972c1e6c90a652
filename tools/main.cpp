// vimu: the virtual IMU's command-line program.
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include <fmt/core.h>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"vimu: a virtual IMU for visual-inertial odometry work (emulator, protocol, host tools)", "vimu"};
  app.set_version_flag("--version", std::string(VIMU_VERSION));
  app.require_subcommand(1);
  const vimu::tools::Command commands[] = {
      vimu::tools::add_demo_command(app),
      vimu::tools::add_emulate_command(app),
      vimu::tools::add_host_command(app),
      vimu::tools::add_decode_command(app),
      vimu::tools::add_pattern_command(app),
      vimu::tools::add_dbc_command(app),
      vimu::tools::add_busload_command(app),
      vimu::tools::add_allan_command(app),
      vimu::tools::add_calibrate_command(app),
      vimu::tools::add_synth_command(app),
      vimu::tools::add_integrate_command(app),
      vimu::tools::add_plot_command(app),
  };
  // CLI11 would say "A subcommand is required" for a misspelt one: name it instead.
  std::string names;
  bool known = false;
  for (const auto& command : commands) {
    names += (names.empty() ? "" : ", ") + command.subcommand->get_name();
    known = known || (argc > 1 && command.subcommand->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !known) {
    fmt::print(stderr, "vimu: unknown subcommand '{}' (one of: {})\n", argv[1], names);
    return vimu::tools::kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? vimu::tools::kExitOk : vimu::tools::kExitUsage;
  }
  for (const auto& command : commands) {
    if (command.subcommand->parsed()) {
      try {
        return command.run();
      } catch (const std::bad_alloc&) {
        fmt::print(stderr, "vimu {}: out of memory (the input or the settings need more than this machine has)\n",
                   command.subcommand->get_name());
        return vimu::tools::kExitFailure;
      } catch (const std::exception& error) {
        fmt::print(stderr, "vimu {}: {}\n", command.subcommand->get_name(), error.what());
        return vimu::tools::kExitFailure;
      }
    }
  }
  return vimu::tools::kExitUsage;
}
