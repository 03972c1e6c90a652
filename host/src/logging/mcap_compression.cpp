#include "vimu/host/logging/mcap_compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <stdexcept>
#include <string>

namespace vimu::host::logging {
namespace {

std::vector<std::uint8_t> lz4_frame(std::span<const std::uint8_t> records) {
  LZ4F_preferences_t preferences{};
  preferences.frameInfo.contentSize = records.size();  // readers size their buffer from it
  std::vector<std::uint8_t> out(LZ4F_compressFrameBound(records.size(), &preferences));
  const std::size_t size = LZ4F_compressFrame(out.data(), out.size(), records.data(), records.size(), &preferences);
  if (LZ4F_isError(size) != 0) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(size));
  out.resize(size);
  return out;
}

// Level 3, zstd's default: images shrink to about the size of their PNGs at a few ms a frame.
std::vector<std::uint8_t> zstd_frame(std::span<const std::uint8_t> records) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(records.size()));
  const std::size_t size = ZSTD_compress(out.data(), out.size(), records.data(), records.size(), 3);
  if (ZSTD_isError(size) != 0) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(size));
  out.resize(size);
  return out;
}

constexpr std::array<McapCompressionRow, 3> kRows = {{
    {"none", "", nullptr},
    {"lz4", "lz4", lz4_frame},
    {"zstd", "zstd", zstd_frame},
}};

}  // namespace

std::span<const McapCompressionRow> mcap_compressions() { return kRows; }

ChunkCompression mcap_compression(std::string_view option) {
  for (const McapCompressionRow& row : kRows) {
    if (row.option == option) return {std::string(row.mcap_name), row.compress};
  }
  throw std::invalid_argument("--mcap-compression must be none, lz4 or zstd, not '" + std::string(option) + "'");
}

}  // namespace vimu::host::logging
