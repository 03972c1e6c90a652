#pragma once
// CAN FD encoding: one 48-byte frame per sample (32-bit values, 64-bit nanosecond time,
// 32-bit counter) and a 24-byte INFO frame. Bytes 0..3 of every frame are CRC-32C over
// (id low byte, id high byte, bytes 4..end). The serial link carries these same frames.
#include <cstdint>

#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/counters.hpp"
#include "vimu/protocol/frame_check.hpp"
#include "vimu/protocol/ids.hpp"
#include "vimu/protocol/sample.hpp"
#include "vimu/protocol/stream_event.hpp"

namespace vimu::protocol::fd {

inline constexpr std::uint8_t kSampleLength = 48;
inline constexpr std::uint8_t kInfoLength = 24;
static_assert(is_valid_fd_length(kSampleLength) && is_valid_fd_length(kInfoLength));

// SAMPLE layout (byte offsets).
inline constexpr std::uint8_t kCrcByte = 0;              // u32
inline constexpr std::uint8_t kCounterByte = 4;          // u32
inline constexpr std::uint8_t kTimeByte = 8;             // u64 ns
inline constexpr std::uint8_t kGyroByte = 16;            // 3 x i32
inline constexpr std::uint8_t kAccelByte = 28;           // 3 x i32
inline constexpr std::uint8_t kTemperatureByte = 40;     // i16, 1/256 degC
inline constexpr std::uint8_t kStatusByte = 42;          // u8
inline constexpr std::uint8_t kSampleReservedByte = 43;  // 43..47 zero
// INFO layout.
inline constexpr std::uint8_t kInfoConfigHashByte = 8;  // u32
inline constexpr std::uint8_t kInfoRateByte = 12;       // u16
inline constexpr std::uint8_t kInfoGyroRangeByte = 14;  // u16 deg/s
inline constexpr std::uint8_t kInfoProtocolByte = 16;
inline constexpr std::uint8_t kInfoProfileByte = 17;
inline constexpr std::uint8_t kInfoAccelRangeByte = 18;  // u8 g
inline constexpr std::uint8_t kInfoFirmwareMajorByte = 19;
inline constexpr std::uint8_t kInfoFirmwareMinorByte = 20;
inline constexpr std::uint8_t kInfoReservedByte = 21;  // 21..23 zero

std::uint32_t frame_crc(std::uint32_t id, const std::uint8_t* data, std::uint8_t length);

void encode_sample(const SampleRecord& sample, std::uint16_t bus_base, std::uint8_t node, CanFrame& out);
void encode_info(const DeviceInfo& info, std::uint32_t info_counter, std::uint16_t bus_base, std::uint8_t node, CanFrame& out);

struct FrameCheck {
  FrameVerdict verdict = FrameVerdict::Foreign;
  std::uint8_t node = 0;
  FrameKind kind = FrameKind::FdSample;
  std::uint32_t counter = 0;
  std::uint16_t intended_id = 0;
};
// Stateless: identity, length, CRC (with misroute search), reserved bytes.
FrameCheck check_frame(const CanFrame& frame, std::uint16_t bus_base);
SampleRecord read_sample(const CanFrame& frame);
DeviceInfo read_info(const CanFrame& frame);

// One node's FD (or serial) frames to stream events: the frame checks and repeat detection
// (same counter as the last frame of its kind: duplicate with the same CRC, stale with
// another). The sequence is judged by the stream guard (host/stream).
class Assembler {
 public:
  explicit Assembler(std::uint8_t node, std::uint16_t bus_base = kDefaultBusBaseId) : node_(node), bus_base_(bus_base) {}
  // Accepted: an event is ready for pop() (its final verdict comes from the stream guard).
  FrameVerdict push(const CanFrame& frame);
  bool pop(StreamEvent& out);
  std::uint8_t node() const { return node_; }

 private:
  struct LastFrame {
    bool seen = false;
    std::uint32_t counter = 0;
    std::uint32_t crc = 0;  // with a matching CRC-32C, equal CRCs mean equal bytes
  };
  std::uint8_t node_;
  std::uint16_t bus_base_;
  LastFrame last_sample_{};
  LastFrame last_info_{};
  bool has_event_ = false;
  StreamEvent event_{};
};

}  // namespace vimu::protocol::fd
