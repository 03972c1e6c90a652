#pragma once
// The chunk compressions of vimu's MCAP bags (--mcap-compression), one row each: none, lz4 (an
// LZ4 frame, Debian's liblz4) and zstd (a Zstandard frame, Debian's libzstd, level 3). A new one
// is a row here.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "vimu/host/logging/mcap_writer.hpp"

namespace vimu::host::logging {

struct McapCompressionRow {
  std::string_view option;                                                       // the --mcap-compression value
  std::string_view mcap_name;                                                    // MCAP's compression string
  std::vector<std::uint8_t> (*compress)(std::span<const std::uint8_t> records);  // null for none
};
std::span<const McapCompressionRow> mcap_compressions();
// The row named `option`; throws std::invalid_argument naming the choices otherwise.
ChunkCompression mcap_compression(std::string_view option);

}  // namespace vimu::host::logging
