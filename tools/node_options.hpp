#pragma once
// Options shared by the subcommands that speak to a bus: node selection and id base.
#include <cstdint>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "options/cli.hpp"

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

// One node number of a list (the command line's number parser: decimal, 0..15).
inline unsigned parse_node_number(const std::string& text, const std::string& list) {
  unsigned value = 0;
  if (!number_problem(text, NumberRange<unsigned>{0, protocol::kMaxNodes - 1U}, value).empty()) {
    throw std::invalid_argument("bad node list '" + list + "': '" + text + "' is not a node 0..15 (use numbers, ranges a-b, commas)");
  }
  return value;
}

// "0-15", "3", "0,2,5-7" -> bit mask; anything else (0x5, 3abc, 1.5, 5-3, empty parts) refused.
inline std::uint16_t parse_node_list(const std::string& text) {
  std::uint32_t mask = 0;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::size_t dash = part.find('-');
    const unsigned first = parse_node_number(part.substr(0, dash), text);
    const unsigned last = dash == std::string::npos ? first : parse_node_number(part.substr(dash + 1), text);
    if (first > last) throw std::invalid_argument("bad node list '" + text + "': the range '" + part + "' runs backwards");
    for (unsigned node = first; node <= last; ++node) mask |= 1U << node;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return static_cast<std::uint16_t>(mask);
}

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
