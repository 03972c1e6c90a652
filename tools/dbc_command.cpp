// vimu dbc: print the DBC for a profile (protocol/vimu.dbc is the default profile's).
#include <cstdio>
#include <stdexcept>

#include <fmt/core.h>

#include "commands.hpp"
#include "vimu/host/io/dbc_text.hpp"
#include "node_options.hpp"
#include "profile_option.hpp"
#include "vimu/drivers/text_file.hpp"

namespace vimu::tools {

Command add_dbc_command(cli::App& app) {
  struct Settings {
    std::string profile{firmware::kDefaultProfileName};
    std::string nodes = "0-15";
    std::uint16_t bus_base = protocol::kDefaultBusBaseId;
    std::string output = "-";
  };
  auto settings = std::make_shared<Settings>();
  cli::App* command = app.add_subcommand(
      "dbc", "Print the DBC file describing the classic and CAN FD frames (LSB sizes depend on the profile's full scale)");
  add_profile_option(*command, settings->profile, "device profile")->capture_default_str();
  add_nodes_option(*command, settings->nodes, "nodes to describe");
  add_bus_base_option(*command, settings->bus_base);
  command->add_option("-o,--output", settings->output, "output file, - for stdout")->capture_default_str();
  return {command, [settings]() {
            host::io::DbcOptions options;
            options.bus_base = settings->bus_base;
            options.node_mask = parse_node_list(settings->nodes);
            const firmware::DeviceProfile& profile = *firmware::find_profile(settings->profile);
            const std::string text = host::io::dbc_text(firmware::device_info(profile, 0), profile.name, profile.description, options);
            if (settings->output == "-") {
              fmt::print("{}", text);
              return kExitOk;
            }
            drivers::write_text_file(settings->output, text);
            return kExitOk;
          }};
}

}  // namespace vimu::tools
