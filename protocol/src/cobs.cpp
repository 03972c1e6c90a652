#include "vimu/protocol/cobs.hpp"

namespace vimu::protocol::cobs {

std::size_t encode(const std::uint8_t* data, std::size_t size, std::uint8_t* out, std::size_t out_capacity) {
  if (out_capacity < max_encoded_size(size)) return 0;
  std::size_t code_index = 0;  // where the current block's code byte goes
  std::size_t write = 1;
  std::uint8_t code = 1;       // 1 + bytes in the current block
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] != 0) {
      out[write++] = data[i];
      ++code;
    }
    if (data[i] == 0 || code == 0xFF) {
      out[code_index] = code;
      code_index = write++;
      code = 1;
      // A full block followed by the end needs no extra code byte.
      if (data[i] != 0 && i + 1 == size) {
        return write - 1;
      }
    }
  }
  out[code_index] = code;
  return write;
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
