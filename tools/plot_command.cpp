// vimu plot: the plotting scripts (Debian's python3-matplotlib) behind one command.
//   vimu plot integration DIR     ground truth vs each method, XY and 3D, errors vs time
//   vimu plot allan RESULTS OUT   Allan deviation with intervals and the fitted terms
//   vimu plot trajectory TUM OUT [TRUTH]   one trajectory, top view and height
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "allan_report.hpp"
#include "commands.hpp"

namespace vimu::tools {

Command add_plot_command(cli::App& app) {
  struct Arguments {
    std::string folder, results, output, trajectory, truth;
  };
  auto a = std::make_shared<Arguments>();
  cli::App* command = app.add_subcommand("plot", "Draw PNG plots: integration results, Allan deviations, trajectories");
  command->require_subcommand(1);
  cli::App* integration = command->add_subcommand(
      "integration", "From a vimu integrate folder: trajectory_xy.png, trajectory_3d.png, errors.png (ground truth vs each method)");
  integration->add_option("folder", a->folder, "output folder of vimu integrate")->required()->check(cli::ExistingDirectory);
  cli::App* allan = command->add_subcommand("allan", "From vimu allan --json results: Allan deviation per axis");
  allan->add_option("results", a->results, "JSON from vimu allan --json")->required()->check(cli::ExistingFile);
  allan->add_option("output", a->output, "PNG to write")->required();
  cli::App* trajectory = command->add_subcommand("trajectory", "One TUM trajectory, top view and height, optionally with a truth");
  trajectory->add_option("trajectory", a->trajectory, "TUM trajectory")->required()->check(cli::ExistingFile);
  trajectory->add_option("output", a->output, "PNG to write")->required();
  trajectory->add_option("truth", a->truth, "EuRoC state CSV to draw beside it")->check(cli::ExistingFile);
  return {command, [a, integration, allan, trajectory] {
            if (integration->parsed()) {
              run_plot_script("integration_plot.py", {a->folder});
              fmt::print("wrote {0}/trajectory_xy.png, {0}/trajectory_3d.png, {0}/errors.png\n", a->folder);
            } else if (allan->parsed()) {
              run_plot_script("allan_plot.py", {a->results, a->output});
              fmt::print("wrote {}\n", a->output);
            } else if (trajectory->parsed()) {
              std::vector<std::string> arguments{a->trajectory, a->output};
              if (!a->truth.empty()) arguments.push_back(a->truth);
              run_plot_script("trajectory_plot.py", arguments);
              fmt::print("wrote {}\n", a->output);
            }
            return kExitOk;
          }};
}

}  // namespace vimu::tools
