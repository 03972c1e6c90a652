#include "vimu/protocol/cobs.hpp"

namespace vimu::protocol::cobs {

std::size_t encode(const std::uint8_t* data, std::size_t size, std::uint8_t* out, std::size_t out_capacity) {
  if (out_capacity < max_encoded_size(size)) return 0;
  // One pass with pointers, a branch per byte (a microcontroller encodes every sample this way).
  std::uint8_t* code_byte = out;  // where the current block's code byte goes
  std::uint8_t* write = out + 1;
  std::uint8_t code = 1;  // 1 + bytes in the current block
  const std::uint8_t* const end = data + size;
  for (const std::uint8_t* p = data; p != end; ++p) {
    if (*p == 0) {
      *code_byte = code;
      code_byte = write++;
      code = 1;
      continue;
    }
    *write++ = *p;
    if (++code == 0xFF) {
      *code_byte = code;
      if (p + 1 == end) return static_cast<std::size_t>(write - out);  // a full block at the end needs no code byte after it
      code_byte = write++;
      code = 1;
    }
  }
  *code_byte = code;
  return static_cast<std::size_t>(write - out);
}

std::ptrdiff_t decode(const std::uint8_t* data, std::size_t size, std::uint8_t* out, std::size_t out_capacity) {
  std::size_t read = 0;
  std::size_t write = 0;
  while (read < size) {
    const std::uint8_t code = data[read++];
    if (code == 0) return -1;
    const std::size_t block = code - 1U;
    if (read + block > size) return -1;
    if (write + block > out_capacity) return -1;
    for (std::size_t i = 0; i < block; ++i) {
      if (data[read] == 0) return -1;
      out[write++] = data[read++];
    }
    // A code below 0xFF marks an implied zero, except at the very end of the packet.
    if (code != 0xFF && read < size) {
      if (write == out_capacity) return -1;
      out[write++] = 0;
    }
  }
  return static_cast<std::ptrdiff_t>(write);
}

}  // namespace vimu::protocol::cobs
