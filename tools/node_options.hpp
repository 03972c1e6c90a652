#pragma once
// Options shared by the subcommands that speak to a bus: node selection and id base.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "options/cli.hpp"

#include "vimu/protocol/ids.hpp"

namespace vimu::tools {

inline cli::Option* add_bus_base_option(cli::App& command, std::uint16_t& bus_base) {
  return command
      .add_option("--bus-base", bus_base,
                  "first CAN id of node 0's block of 16 ids (multiple of 16, at most 0x6F0)")
      ->capture_default_str()
      ->check([](const std::string& text) {
        try {
          const unsigned long value = std::stoul(text, nullptr, 0);
          if (value > 0xFFFF || !protocol::is_valid_bus_base(static_cast<std::uint16_t>(value))) {
            return std::string("bus base must be a multiple of 16 no larger than 0x6F0");
          }
        } catch (const std::exception&) {
          return std::string("bus base must be a number");
        }
        return std::string();
      });
}

// "0-15", "3", "0,2,5-7" -> bit mask.
inline std::uint16_t parse_node_list(const std::string& text) {
  std::uint32_t mask = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::size_t dash = part.find('-');
    std::size_t used = 0;
    const unsigned long first = std::stoul(part.substr(0, dash), &used);
    unsigned long last = first;
    if (dash != std::string::npos) last = std::stoul(part.substr(dash + 1));
    if (first > last || last >= protocol::kMaxNodes) throw std::invalid_argument("nodes are 0..15");
    for (unsigned long node = first; node <= last; ++node) mask |= 1U << node;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return static_cast<std::uint16_t>(mask);
}

inline cli::Option* add_nodes_option(cli::App& command, std::string& nodes, const std::string& help) {
  return command.add_option("--nodes", nodes, help + " (e.g. 0-15, 3, 0,2,5-7)")
      ->capture_default_str()
      ->check([](const std::string& text) {
        try {
          parse_node_list(text);
        } catch (const std::exception&) {
          return "bad node list '" + text + "': use numbers 0..15, ranges a-b, commas";
        }
        return std::string();
      });
}

}  // namespace vimu::tools
