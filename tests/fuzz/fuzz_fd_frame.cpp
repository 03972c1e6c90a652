// libFuzzer: arbitrary CAN FD frames into the FD receiver (with CRC fixed up half the time).
#include <cstddef>
#include <cstdint>

#include "vimu/protocol/fd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vimu::protocol::fd::Receiver receiver(0);
  std::size_t offset = 0;
  while (offset + 3 <= size) {
    vimu::protocol::CanFrame frame;
    frame.format = vimu::protocol::FrameFormat::Fd;
    frame.id = static_cast<std::uint32_t>(data[offset] | (data[offset + 1] << 8)) & 0x7FFU;
    const std::uint8_t meta = data[offset + 2];
    frame.length = static_cast<std::uint8_t>(meta & 0x3F);
    offset += 3;
    for (std::size_t i = 0; i < frame.length && offset < size; ++i) frame.data[i] = data[offset++];
    if ((meta & 0x40) != 0 && frame.length >= 4) {
      const std::uint32_t crc = vimu::protocol::fd::frame_crc(frame.id, frame.data.data(), frame.length);
      for (std::size_t i = 0; i < 4; ++i) frame.data[i] = static_cast<std::uint8_t>(crc >> (8 * i));
    }
    vimu::protocol::SampleRecord sample;
    receiver.push(frame, sample);
  }
  return 0;
}
