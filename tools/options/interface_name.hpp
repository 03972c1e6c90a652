#pragma once
// A CAN interface name as written into candump logs: what the kernel allows (IFNAMSIZ 16
// with the NUL) and nothing the log format uses as a separator.
#include <string>

namespace vimu::tools {

inline std::string interface_name_problem(const std::string& name) {
  if (name.empty() || name.size() > 15) return "interface name '" + name + "' must have 1 to 15 characters";
  for (const char c : name) {
    if (c <= ' ' || c == '/' || c == ':' || c == ')' || c == '(' || c == '#' || c > '~') {
      return "interface name '" + name + "' has a character candump logs cannot carry";
    }
  }
  return {};
}

}  // namespace vimu::tools
