#pragma once
// Writes the DBC description of vimu's classic and CAN FD frames for one device profile,
// from the signal tables in protocol/classic_signals.hpp and protocol/fd_signals.hpp.
#include <cstdint>
#include <string>

#include "vimu/firmware/profiles.hpp"

namespace vimu::tools {

struct DbcOptions {
  std::uint16_t bus_base = 0x100;
  std::uint16_t node_mask = 0xFFFF;  // bit n: describe node n
};

std::string write_dbc(const firmware::DeviceProfile& profile, const DbcOptions& options);

}  // namespace vimu::tools
