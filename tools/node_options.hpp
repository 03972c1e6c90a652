#pragma once
// Options shared by the subcommands that speak to a bus: node selection and id base.
#include <cstdint>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "options/cli.hpp"

#include "vimu/host/io/node_list.hpp"
#include "vimu/protocol/ids.hpp"

namespace vimu::tools {

// "0x100" or "256": a multiple of 16 that keeps all 16 nodes' blocks in the 11-bit space.
inline cli::Option* add_bus_base_option(cli::App& command, std::uint16_t& bus_base) {
  static const std::string kRule = fmt::format("a multiple of 16 from 0 to {:#x}", protocol::kMaxBusBaseId);
  return command.add_option("--bus-base", bus_base, "first CAN id of node 0's block of 16 ids (" + kRule + "; decimal or 0x hex)")
      ->capture_default_str()
      ->transform([](std::string& text) {
        std::uint16_t value = 0;
        const std::string problem = number_problem(text, NumberRange<std::uint16_t>{0, 0xFFFF}, value, true);
        if (!problem.empty()) return problem;
        if (!protocol::is_valid_bus_base(value)) return fmt::format("{} is not {}", text, kRule);
        text = std::to_string(value);
        return std::string();
      });
}

using host::io::parse_node_list;

inline cli::Option* add_nodes_option(cli::App& command, std::string& nodes, const std::string& help) {
  return command.add_option("--nodes", nodes, help + " (e.g. 0-15, 3, 0,2,5-7)")->capture_default_str()->check([](const std::string& text) {
    try {
      parse_node_list(text);
    } catch (const std::exception& error) {
      return std::string(error.what());
    }
    return std::string();
  });
}

}  // namespace vimu::tools
