#pragma once
// A CAN frame as the protocol layer sees it: independent of SocketCAN's struct so that the
// firmware can use it; drivers convert to and from the kernel layout.
#include <array>
#include <cstddef>
#include <cstdint>

namespace vimu::protocol {

inline constexpr std::size_t kClassicMaxData = 8;
inline constexpr std::size_t kFdMaxData = 64;

enum class FrameFormat : std::uint8_t { Classic, Fd };

// CAN FD flag bits as in linux/can.h (CANFD_BRS, CANFD_ESI, CANFD_FDF).
inline constexpr std::uint8_t kFdFlagBitRateSwitch = 0x01;
inline constexpr std::uint8_t kFdFlagErrorState = 0x02;

struct CanFrame {
  std::uint32_t id = 0;  // 11-bit standard identifier (vimu uses no extended ids)
  bool extended = false;
  FrameFormat format = FrameFormat::Classic;
  std::uint8_t fd_flags = 0;
  std::uint8_t length = 0;  // bytes of data in use
  std::array<std::uint8_t, kFdMaxData> data{};
};

// Valid CAN FD data lengths; classic frames use 0..8.
constexpr bool is_valid_fd_length(std::size_t length) {
  return length <= 8 || length == 12 || length == 16 || length == 20 || length == 24 || length == 32 || length == 48 || length == 64;
}

}  // namespace vimu::protocol
