// libFuzzer: an arbitrary serial byte stream through COBS deframing, FD assembly and the
// stream guard (invariants: checked_decoder.hpp).
// Also checks that every decoded packet re-encodes to bytes the decoder accepts again.
#include <cstddef>
#include <cstdint>

#include "checked_decoder.hpp"
#include "vimu/protocol/fd.hpp"
#include "vimu/protocol/serial.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vimu::protocol::serial::Decoder decoder;
  vimu::fuzz::CheckedDecoder checked;
  vimu::protocol::CanFrame frame;
  for (std::size_t i = 0; i < size; ++i) {
    if (!decoder.push(data[i], frame)) continue;
    checked.push(frame, static_cast<std::int64_t>(i) * 100'000);
    std::uint8_t wire[vimu::protocol::serial::kMaxWireBytes];
    const std::size_t encoded = vimu::protocol::serial::encode_packet(frame, wire, sizeof wire);
    if (encoded == 0) __builtin_trap();
    vimu::protocol::serial::Decoder again;
    vimu::protocol::CanFrame copy;
    bool got = false;
    for (std::size_t j = 0; j < encoded; ++j) got = again.push(wire[j], copy) || got;
    if (!got || copy.id != frame.id || copy.length != frame.length) __builtin_trap();
  }
  checked.finish_and_check();
  return 0;
}
