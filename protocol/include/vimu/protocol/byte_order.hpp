#pragma once
// Little-endian field access on byte buffers. Every vimu wire field is little-endian;
// these helpers are the only place bytes are assembled, so a byte-order bug has one home.
#include <cstddef>
#include <cstdint>

namespace vimu::protocol {

constexpr void store_le16(std::uint8_t* out, std::uint16_t value) {
  out[0] = static_cast<std::uint8_t>(value);
  out[1] = static_cast<std::uint8_t>(value >> 8U);
}
constexpr void store_le32(std::uint8_t* out, std::uint32_t value) {
  for (std::size_t i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(value >> (8U * i));
}
constexpr void store_le64(std::uint8_t* out, std::uint64_t value) {
  for (std::size_t i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(value >> (8U * i));
}
constexpr std::uint16_t load_le16(const std::uint8_t* in) { return static_cast<std::uint16_t>(in[0] | (in[1] << 8U)); }
constexpr std::uint32_t load_le32(const std::uint8_t* in) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < 4; ++i) value |= static_cast<std::uint32_t>(in[i]) << (8U * i);
  return value;
}
constexpr std::uint64_t load_le64(const std::uint8_t* in) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < 8; ++i) value |= static_cast<std::uint64_t>(in[i]) << (8U * i);
  return value;
}
constexpr void store_le16s(std::uint8_t* out, std::int16_t value) { store_le16(out, static_cast<std::uint16_t>(value)); }
constexpr void store_le32s(std::uint8_t* out, std::int32_t value) { store_le32(out, static_cast<std::uint32_t>(value)); }
constexpr std::int16_t load_le16s(const std::uint8_t* in) { return static_cast<std::int16_t>(load_le16(in)); }
constexpr std::int32_t load_le32s(const std::uint8_t* in) { return static_cast<std::int32_t>(load_le32(in)); }

}  // namespace vimu::protocol
