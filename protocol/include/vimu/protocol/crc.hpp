#pragma once
// The CRCs of the wire format, table-driven with tables built at compile time.
//   CRC-8/SAE-J1850: poly 0x1D, init 0xFF, no reflection, xorout 0xFF, check 0x4B.
//   CRC-16/M17: poly 0x5935 (Koopman 0xAC9A), init 0xFFFF, no reflection, xorout 0, check
//   0x772B; Hamming distance 5 up to 241 bits (every error of up to 4 bits is caught).
//   CRC-32C (Castagnoli): poly 0x1EDC6F41 (reflected 0x82F63B78), init/xorout 0xFFFFFFFF,
//   reflected in and out, check 0xE3069283.
// Incremental form (begin/update/finish) because frame CRCs cover the CAN id and then the
// payload without copying them into one buffer.
#include <array>
#include <cstddef>
#include <cstdint>

namespace vimu::protocol {

namespace crc_detail {
constexpr std::array<std::uint8_t, 256> make_crc8_table(std::uint8_t poly) {
  std::array<std::uint8_t, 256> table{};
  for (std::size_t i = 0; i < 256; ++i) {
    auto crc = static_cast<std::uint8_t>(i);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80U) != 0 ? static_cast<std::uint8_t>((crc << 1U) ^ poly) : static_cast<std::uint8_t>(crc << 1U);
    }
    table[i] = crc;
  }
  return table;
}
// The reflected CRC-32 of every `Bits`-bit input: 8 bits (a byte table) or 4 (a nibble table).
template <unsigned Bits = 8>
constexpr std::array<std::uint32_t, 1U << Bits> make_crc32_reflected_table(std::uint32_t reflected_poly) {
  std::array<std::uint32_t, 1U << Bits> table{};
  for (std::uint32_t i = 0; i < (1U << Bits); ++i) {
    std::uint32_t crc = i;
    for (unsigned bit = 0; bit < Bits; ++bit) crc = (crc & 1U) != 0 ? (crc >> 1U) ^ reflected_poly : crc >> 1U;
    table[i] = crc;
  }
  return table;
}
inline constexpr auto kCrc8SaeJ1850Table = make_crc8_table(0x1D);
// Slicing by four (1 KB): slice k maps a byte to its CRC followed by k zero bytes, so four bytes
// take one dependent lookup instead of four (the table CRC is linear: T[a ^ b] = T[a] ^ T[b]).
constexpr std::array<std::array<std::uint8_t, 256>, 4> make_crc8_slices(const std::array<std::uint8_t, 256>& table) {
  std::array<std::array<std::uint8_t, 256>, 4> slices{};
  slices[0] = table;
  for (std::size_t k = 1; k < slices.size(); ++k) {
    for (std::size_t i = 0; i < 256; ++i) slices[k][i] = table[slices[k - 1][i]];
  }
  return slices;
}
inline constexpr auto kCrc8SaeJ1850Slices = make_crc8_slices(kCrc8SaeJ1850Table);
inline constexpr auto kCrc32cTable = make_crc32_reflected_table(0x82F63B78U);
// CRC-16/M17 a nibble at a time (32 bytes of table): it covers 22 bytes per classic
// sample, where a byte table's speed is not needed.
constexpr std::array<std::uint16_t, 16> make_crc16_nibble_table(std::uint16_t poly) {
  std::array<std::uint16_t, 16> table{};
  for (std::uint32_t i = 0; i < 16; ++i) {
    auto crc = static_cast<std::uint16_t>(i << 12U);
    for (int bit = 0; bit < 4; ++bit) {
      crc = (crc & 0x8000U) != 0 ? static_cast<std::uint16_t>((crc << 1U) ^ poly) : static_cast<std::uint16_t>(crc << 1U);
    }
    table[i] = crc;
  }
  return table;
}
inline constexpr auto kCrc16M17NibbleTable = make_crc16_nibble_table(0x5935);

// CRC-32C a nibble at a time from a 16-entry table (64 bytes instead of 1 KB): what a board
// with little flash uses (VIMU_PROTOCOL_SMALL_CRC_TABLES, the Cortex-M image); same CRC.
inline constexpr auto kCrc32cNibbleTable = make_crc32_reflected_table<4>(0x82F63B78U);
constexpr std::uint32_t crc32c_byte_by_table(std::uint32_t crc, std::uint8_t byte) {
  return kCrc32cTable[(crc ^ byte) & 0xFFU] ^ (crc >> 8U);
}
constexpr std::uint32_t crc32c_byte_by_nibbles(std::uint32_t crc, std::uint8_t byte) {
  crc = kCrc32cNibbleTable[(crc ^ byte) & 0x0FU] ^ (crc >> 4U);
  return kCrc32cNibbleTable[(crc ^ (static_cast<std::uint32_t>(byte) >> 4U)) & 0x0FU] ^ (crc >> 4U);
}
#if defined(VIMU_PROTOCOL_SMALL_CRC_TABLES)
inline constexpr auto crc32c_byte = crc32c_byte_by_nibbles;
inline constexpr bool kCrc32cSlices = false;
#else
inline constexpr auto crc32c_byte = crc32c_byte_by_table;
inline constexpr bool kCrc32cSlices = true;
#endif
// Slicing by eight (8 KB, where the tables are not small): slice k maps a byte to its CRC
// followed by k zero bytes, so eight bytes take one dependent step instead of eight (a CAN FD
// sample's 46 bytes: 11 steps instead of 46).
constexpr std::array<std::array<std::uint32_t, 256>, 8> make_crc32c_slices() {
  std::array<std::array<std::uint32_t, 256>, 8> slices{};
  if constexpr (kCrc32cSlices) {
    slices[0] = kCrc32cTable;
    for (std::size_t k = 1; k < slices.size(); ++k) {
      for (std::size_t i = 0; i < 256; ++i) slices[k][i] = crc32c_byte_by_table(slices[k - 1][i], 0);
    }
  }
  return slices;
}
inline constexpr auto kCrc32cSlicesTable = make_crc32c_slices();
constexpr std::uint32_t crc32c_eight(std::uint32_t crc, const std::uint8_t* data) {
  const auto& s = kCrc32cSlicesTable;
  crc ^= static_cast<std::uint32_t>(data[0]) | (static_cast<std::uint32_t>(data[1]) << 8U) | (static_cast<std::uint32_t>(data[2]) << 16U) |
         (static_cast<std::uint32_t>(data[3]) << 24U);
  return s[7][crc & 0xFFU] ^ s[6][(crc >> 8U) & 0xFFU] ^ s[5][(crc >> 16U) & 0xFFU] ^ s[4][crc >> 24U] ^ s[3][data[4]] ^ s[2][data[5]] ^
         s[1][data[6]] ^ s[0][data[7]];
}
}  // namespace crc_detail

struct Crc8SaeJ1850 {
  static constexpr std::uint8_t kInit = 0xFF;
  static constexpr std::uint8_t kXorOut = 0xFF;
  static constexpr std::uint8_t update(std::uint8_t crc, const std::uint8_t* data, std::size_t size) {
    std::size_t i = 0;
    for (; i + 4 <= size; i += 4) crc = update(crc, data[i], data[i + 1], data[i + 2], data[i + 3]);
    for (; i < size; ++i) crc = crc_detail::kCrc8SaeJ1850Table[crc ^ data[i]];
    return crc;
  }
  static constexpr std::uint8_t update(std::uint8_t crc, std::uint8_t byte) { return crc_detail::kCrc8SaeJ1850Table[crc ^ byte]; }
  // Four bytes in order, by the slices.
  static constexpr std::uint8_t update(std::uint8_t crc, std::uint8_t b0, std::uint8_t b1, std::uint8_t b2, std::uint8_t b3) {
    const auto& slice = crc_detail::kCrc8SaeJ1850Slices;
    return static_cast<std::uint8_t>(slice[3][crc ^ b0] ^ slice[2][b1] ^ slice[1][b2] ^ slice[0][b3]);
  }
  static constexpr std::uint8_t finish(std::uint8_t crc) { return static_cast<std::uint8_t>(crc ^ kXorOut); }
  static constexpr std::uint8_t compute(const std::uint8_t* data, std::size_t size) { return finish(update(kInit, data, size)); }
};

struct Crc32c {
  static constexpr std::uint32_t kInit = 0xFFFFFFFFU;
  static constexpr std::uint32_t kXorOut = 0xFFFFFFFFU;
  static constexpr std::uint32_t update(std::uint32_t crc, const std::uint8_t* data, std::size_t size) {
    std::size_t i = 0;
    if constexpr (crc_detail::kCrc32cSlices) {
      for (; i + 8 <= size; i += 8) crc = crc_detail::crc32c_eight(crc, data + i);
    }
    for (; i < size; ++i) crc = crc_detail::crc32c_byte(crc, data[i]);
    return crc;
  }
  static constexpr std::uint32_t update(std::uint32_t crc, std::uint8_t byte) { return crc_detail::crc32c_byte(crc, byte); }
  static constexpr std::uint32_t finish(std::uint32_t crc) { return crc ^ kXorOut; }
  static constexpr std::uint32_t compute(const std::uint8_t* data, std::size_t size) { return finish(update(kInit, data, size)); }
};

struct Crc16M17 {
  static constexpr std::uint16_t kInit = 0xFFFF;
  static constexpr std::uint16_t update(std::uint16_t crc, std::uint8_t byte) {
    const auto& table = crc_detail::kCrc16M17NibbleTable;
    crc = static_cast<std::uint16_t>(table[((crc >> 12U) ^ (byte >> 4U)) & 0x0FU] ^ (crc << 4U));
    return static_cast<std::uint16_t>(table[((crc >> 12U) ^ byte) & 0x0FU] ^ (crc << 4U));
  }
  static constexpr std::uint16_t update(std::uint16_t crc, const std::uint8_t* data, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) crc = update(crc, data[i]);
    return crc;
  }
  static constexpr std::uint16_t compute(const std::uint8_t* data, std::size_t size) { return update(kInit, data, size); }
};

namespace crc_detail {
inline constexpr std::uint8_t kCheckInput[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
static_assert(Crc8SaeJ1850::compute(kCheckInput, 9) == 0x4B, "CRC-8/SAE-J1850 check value");
static_assert(Crc32c::compute(kCheckInput, 9) == 0xE3069283U, "CRC-32C check value");
static_assert(Crc16M17::compute(kCheckInput, 9) == 0x772BU, "CRC-16/M17 check value");
constexpr std::uint32_t crc32c_by_nibbles(const std::uint8_t* data, std::size_t size) {
  std::uint32_t crc = Crc32c::kInit;
  for (std::size_t i = 0; i < size; ++i) crc = crc32c_byte_by_nibbles(crc, data[i]);
  return crc ^ Crc32c::kXorOut;
}
static_assert(crc32c_by_nibbles(kCheckInput, 9) == 0xE3069283U, "CRC-32C check value, nibble tables");
}  // namespace crc_detail

}  // namespace vimu::protocol
