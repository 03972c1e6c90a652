#include "vimu/protocol/serial.hpp"

#include <array>

#include "vimu/protocol/byte_order.hpp"

namespace vimu::protocol::serial {

std::size_t encode_packet(const CanFrame& frame, std::uint8_t* out, std::size_t out_capacity) {
  if (frame.length > kFdMaxData) return 0;
  std::array<std::uint8_t, kMaxPacket> packet{};
  store_le16(packet.data(), static_cast<std::uint16_t>(frame.id));
  for (std::size_t i = 0; i < frame.length; ++i) packet[kIdBytes + i] = frame.data[i];
  const std::size_t packet_size = kIdBytes + frame.length;
  if (out_capacity < 1) return 0;
  const std::size_t encoded = cobs::encode(packet.data(), packet_size, out, out_capacity - 1U);
  if (encoded == 0) return 0;
  out[encoded] = 0x00;
  return encoded + 1U;
}

bool Decoder::push(std::uint8_t byte, CanFrame& frame) {
  if (!stream_.push(byte)) return false;
  const std::size_t size = stream_.packet_size();
  if (size < kIdBytes || !is_valid_fd_length(size - kIdBytes)) {
    ++bad_packet_length_;
    stream_.count_discarded(size);
    return false;
  }
  frame = CanFrame{};
  frame.format = FrameFormat::Fd;
  frame.id = load_le16(stream_.packet());
  frame.length = static_cast<std::uint8_t>(size - kIdBytes);
  for (std::size_t i = 0; i < frame.length; ++i) frame.data[i] = stream_.packet()[kIdBytes + i];
  return true;
}

}  // namespace vimu::protocol::serial
