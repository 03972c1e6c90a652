#pragma once
// Serial link framing: each packet is one CAN FD frame of the fd:: encoding written as
// (id low byte, id high byte, data bytes), COBS-encoded and followed by a 0x00 delimiter.
// The frame's own CRC-32C protects it; the packet length gives the data length.
#include <cstddef>
#include <cstdint>

#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/cobs.hpp"

namespace vimu::protocol::serial {

inline constexpr std::size_t kIdBytes = 2;
inline constexpr std::size_t kMaxPacket = kIdBytes + kFdMaxData;
// Worst-case bytes on the wire for one packet, delimiter included.
inline constexpr std::size_t kMaxWireBytes = cobs::max_encoded_size(kMaxPacket) + 1U;

// Writes the delimited packet for `frame` into `out`; returns bytes written, 0 if no room.
std::size_t encode_packet(const CanFrame& frame, std::uint8_t* out, std::size_t out_capacity);

struct DecoderCounters {
  cobs::StreamCounters cobs;
  std::uint64_t bad_packet_length = 0;  // decoded packet too short or not a valid FD length
};

// Byte stream in, CAN FD frames out. Packets that are not well-formed frames are
// discarded and counted; frame-level checks (CRC, counters) belong to fd::Receiver.
class Decoder {
 public:
  bool push(std::uint8_t byte, CanFrame& frame);
  DecoderCounters counters() const { return {stream_.counters(), bad_packet_length_}; }
  std::size_t pending() const { return stream_.pending(); }
  void discard_pending() { stream_.discard_pending(); }  // at a hang-up: the torn packet is lost

 private:
  cobs::StreamDecoder<kMaxPacket> stream_{};
  std::uint64_t bad_packet_length_ = 0;
};

}  // namespace vimu::protocol::serial
