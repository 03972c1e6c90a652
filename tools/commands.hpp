#pragma once
// Each subcommand of `vimu` registers itself on the app; the returned function runs it
// after parsing and gives the exit status.
#include <functional>

#include "options/cli.hpp"

namespace vimu::tools {

struct Command {
  cli::App* subcommand;
  std::function<int()> run;
};

Command add_allan_command(cli::App& app);
Command add_calibrate_command(cli::App& app);
Command add_decode_command(cli::App& app);
Command add_dbc_command(cli::App& app);
Command add_pattern_command(cli::App& app);
Command add_busload_command(cli::App& app);
Command add_emulate_command(cli::App& app);
Command add_host_command(cli::App& app);
Command add_demo_command(cli::App& app);
Command add_synth_command(cli::App& app);
Command add_integrate_command(cli::App& app);
Command add_plot_command(cli::App& app);

// Exit statuses shared by all subcommands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the input or the run was bad (message on stderr)
inline constexpr int kExitUsage = 2;    // the command line was bad

}  // namespace vimu::tools
