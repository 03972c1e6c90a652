// libFuzzer: arbitrary CAN FD frames (CRC fixed up half the time) into FD assembly and the
// stream guard, under the invariants of checked_decoder.hpp.
#include <cstddef>
#include <cstdint>

#include "checked_decoder.hpp"
#include "vimu/protocol/fd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vimu::fuzz::CheckedDecoder decoder;
  std::size_t offset = 0;
  std::int64_t time_ns = 0;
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
    time_ns += (meta & 0x80) != 0 ? 5'000'000 : 1'000;
    decoder.push(frame, time_ns);
  }
  decoder.finish_and_check();
  return 0;
}
