#pragma once
// CAN identifier plan. Each node (0..15) owns a block of 16 standard ids starting at
// bus_base + 16 * node, so one mask filter (id & 0x7F0) selects a node; within a block the
// offset is the frame kind, lower offsets winning arbitration (rate data first).
#include <cstdint>

namespace vimu::protocol {

inline constexpr std::uint16_t kDefaultBusBaseId = 0x100;
inline constexpr std::uint8_t kMaxNodes = 16;
inline constexpr std::uint16_t kIdsPerNode = 16;
inline constexpr std::uint16_t kNodeMask = 0x7F0;
inline constexpr std::uint16_t kMaxStandardId = 0x7FF;

enum class FrameKind : std::uint8_t {
  Rate = 0,      // classic: 3 x int16 gyro
  Accel = 1,     // classic: 3 x int16 accel
  Time = 2,      // classic: sensor time, temperature, status
  Info = 3,      // classic: device description, multiplexed pages
  FdSample = 4,  // CAN FD / serial: one whole sample
  FdInfo = 5,    // CAN FD / serial: whole device description
};
inline constexpr std::uint8_t kFrameKindCount = 6;
inline constexpr std::uint8_t kClassicKindCount = 4;

constexpr const char* frame_kind_name(FrameKind kind) {
  switch (kind) {
    case FrameKind::Rate:
      return "RATE";
    case FrameKind::Accel:
      return "ACCEL";
    case FrameKind::Time:
      return "TIME";
    case FrameKind::Info:
      return "INFO";
    case FrameKind::FdSample:
      return "FD_SAMPLE";
    case FrameKind::FdInfo:
      return "FD_INFO";
  }
  return "?";
}

// The largest bus base that keeps all 16 nodes' blocks inside the 11-bit space.
inline constexpr std::uint16_t kMaxBusBaseId = kMaxStandardId + 1 - kMaxNodes * kIdsPerNode;

constexpr bool is_valid_bus_base(std::uint16_t bus_base) { return bus_base <= kMaxBusBaseId && (bus_base % kIdsPerNode) == 0; }

constexpr std::uint16_t frame_id(std::uint16_t bus_base, std::uint8_t node, FrameKind kind) {
  return static_cast<std::uint16_t>(bus_base + kIdsPerNode * node + static_cast<std::uint16_t>(kind));
}

// Node sets are 16-bit masks, bit n for node n.
constexpr bool node_in_mask(std::uint16_t node_mask, std::uint8_t node) { return ((static_cast<unsigned>(node_mask) >> node) & 1U) != 0; }

struct IdentifiedFrame {
  bool valid = false;  // false: not a vimu id on this bus
  std::uint8_t node = 0;
  FrameKind kind = FrameKind::Rate;
};

constexpr IdentifiedFrame identify_id(std::uint16_t bus_base, std::uint32_t id) {
  if (id < bus_base || id > kMaxStandardId) return {};
  const std::uint32_t offset = id - bus_base;
  const std::uint32_t node = offset / kIdsPerNode;
  const std::uint32_t kind = offset % kIdsPerNode;
  if (node >= kMaxNodes || kind >= kFrameKindCount) return {};
  return {true, static_cast<std::uint8_t>(node), static_cast<FrameKind>(kind)};
}

}  // namespace vimu::protocol
