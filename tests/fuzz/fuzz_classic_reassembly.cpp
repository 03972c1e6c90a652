// libFuzzer: arbitrary frame sequences into classic assembly and the stream guard
// (checked_decoder.hpp states the invariants). Input is a series of records: 2 bytes id,
// 1 byte flags/length, then up to 8 data bytes.
#include <array>
#include <cstddef>
#include <cstdint>

#include "checked_decoder.hpp"
#include "vimu/protocol/classic.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vimu::fuzz::CheckedDecoder decoder;
  std::size_t offset = 0;
  std::int64_t time_ns = 0;
  std::array<std::uint8_t, 64> last_rate{}, last_accel{};
  while (offset + 3 <= size) {
    vimu::protocol::CanFrame frame;
    frame.id = static_cast<std::uint32_t>(data[offset] | (data[offset + 1] << 8)) & 0x7FFU;
    const std::uint8_t meta = data[offset + 2];
    frame.length = static_cast<std::uint8_t>(meta & 0x0F);
    if (frame.length > 8) frame.length = 8;
    frame.format = (meta & 0x80) != 0 ? vimu::protocol::FrameFormat::Fd : vimu::protocol::FrameFormat::Classic;
    frame.extended = (meta & 0x40) != 0;
    offset += 3;
    for (std::size_t i = 0; i < frame.length && offset < size; ++i) frame.data[i] = data[offset++];
    // Fix up the CRC half of the time so that the fuzzer reaches the stream logic: a TIME
    // frame (offset 2) gets the sample check over the last RATE and ACCEL frames seen.
    const std::uint32_t offset_in_node = frame.id & 0x0FU;
    if ((meta & 0x20) != 0 && offset_in_node == 2) {
      const std::uint16_t check = vimu::protocol::classic::sample_crc(last_rate.data(), last_accel.data(), frame);
      frame.data[0] = static_cast<std::uint8_t>(check & 0xFFU);
      frame.data[1] = static_cast<std::uint8_t>(check >> 8U);
    } else if ((meta & 0x20) != 0) {
      frame.data[0] = vimu::protocol::classic::frame_crc(frame.id, frame.data.data());
    }
    if (offset_in_node == 0) last_rate = frame.data;
    if (offset_in_node == 1) last_accel = frame.data;
    time_ns += (meta & 0x10) != 0 ? 5'000'000 : 1'000;
    decoder.push(frame, time_ns);
  }
  decoder.finish_and_check();
  return 0;
}
