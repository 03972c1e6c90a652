// vimu: the virtual IMU's command-line program.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include <stdio_ext.h>
#include <unistd.h>

#include <system_error>

#include <fmt/core.h>

#include "commands.hpp"
#include "vimu/drivers/text_file.hpp"

namespace {

// Output lost on a full disk, past a file-size limit or on a closed pipe is a failure, not a
// success; a redirected file is cut back to its last whole line (what stdio still holds is
// dropped). A command writing binary records to the standard output cuts them itself and
// clears the error.
int standard_output_failed(const std::string& command, int error) {
  __fpurge(stdout);
  vimu::drivers::cut_to_last_record(STDOUT_FILENO);
  fmt::print(stderr, "vimu {}: cannot write the standard output: {}\n", command, std::strerror(error));
  return vimu::tools::kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  // Past a file-size limit (ulimit -f) a write fails with EFBIG and is reported like a full
  // disk, naming the file, instead of the process dying silently by SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  vimu::tools::cli::Program program{"vimu: a virtual IMU for visual-inertial odometry work (emulator, protocol, host tools)", "vimu",
                                    std::string(VIMU_VERSION)};
  vimu::tools::cli::App& app = program.app();
  const vimu::tools::Command commands[] = {
      vimu::tools::add_demo_command(app),    vimu::tools::add_emulate_command(app),   vimu::tools::add_host_command(app),
      vimu::tools::add_decode_command(app),  vimu::tools::add_pattern_command(app),   vimu::tools::add_dbc_command(app),
      vimu::tools::add_busload_command(app), vimu::tools::add_allan_command(app),     vimu::tools::add_calibrate_command(app),
      vimu::tools::add_synth_command(app),   vimu::tools::add_integrate_command(app), vimu::tools::add_plot_command(app),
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
  int exit_status = vimu::tools::kExitOk;
  if (!program.parse(argc, argv, exit_status)) return exit_status;
  for (const auto& command : commands) {
    if (command.subcommand->parsed()) {
      try {
        const int status = command.run();
        if (std::fflush(stdout) != 0 || std::ferror(stdout) != 0) return standard_output_failed(command.subcommand->get_name(), errno);
        return status;
      } catch (const std::bad_alloc&) {
        fmt::print(stderr, "vimu {}: out of memory (the input or the settings need more than this machine has)\n",
                   command.subcommand->get_name());
        return vimu::tools::kExitFailure;
      } catch (const std::system_error& error) {
        if (std::ferror(stdout) != 0) return standard_output_failed(command.subcommand->get_name(), error.code().value());
        fmt::print(stderr, "vimu {}: {}\n", command.subcommand->get_name(), error.what());
        return vimu::tools::kExitFailure;
      } catch (const std::exception& error) {
        fmt::print(stderr, "vimu {}: {}\n", command.subcommand->get_name(), error.what());
        return vimu::tools::kExitFailure;
      }
    }
  }
  return vimu::tools::kExitUsage;
}
