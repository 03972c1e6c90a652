#pragma once
// Node lists as users write them ("0-15", "3", "0,2,5-7"): the --nodes of decode, host and dbc,
// parsed by the one number parser (number_parse.hpp), so 0x5, 3abc and 1.5 are refused.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "vimu/host/io/number_parse.hpp"
#include "vimu/protocol/ids.hpp"

namespace vimu::host::io {

// One node number of a list (the command line's number parser: decimal, 0..15).
inline unsigned parse_node_number(const std::string& text, const std::string& list) {
  unsigned value = 0;
  if (!number_problem(text, NumberRange<unsigned>{0, protocol::kMaxNodes - 1U}, value).empty()) {
    throw std::invalid_argument("bad node list '" + list + "': '" + text + "' is not a node 0..15 (use numbers, ranges a-b, commas)");
  }
  return value;
}

// "0-15", "3", "0,2,5-7" -> bit mask; anything else (0x5, 3abc, 1.5, 5-3, empty parts) refused
// with std::invalid_argument naming the list and the part.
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

}  // namespace vimu::host::io
