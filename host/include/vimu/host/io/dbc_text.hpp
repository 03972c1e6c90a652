#pragma once
// The DBC description of vimu's classic and CAN FD frames for one device (its ranges and rate
// scale the signals), from the signal tables in protocol/classic_signals.hpp and
// protocol/fd_signals.hpp: what CAN tools (canmatrix, cantools, SavvyCAN) decode frames with.
#include <cstdint>
#include <string>
#include <string_view>

#include "vimu/protocol/sample.hpp"

namespace vimu::host::io {

struct DbcOptions {
  std::uint16_t bus_base = 0x100;
  std::uint16_t node_mask = 0xFFFF;  // bit n: describe node n
};

// `info`: the device's rate and ranges (as its INFO frame carries them); `profile_name` and
// `description` name it in the file. Cost: a few KiB of text per node described.
std::string dbc_text(const protocol::DeviceInfo& info, std::string_view profile_name, std::string_view description,
                     const DbcOptions& options);

}  // namespace vimu::host::io
