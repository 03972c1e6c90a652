#pragma once
// Link occupancy of a vimu stream, from the frame formats of ISO 11898-1:2015 (11-bit ids)
// and 8N1 serial. Used to refuse configurations a link cannot carry and for the tables in
// protocol/README.md. Integer arithmetic: times in nanoseconds, loads in parts per million.
#include <cstdint>

#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/cobs.hpp"
#include "vimu/protocol/fd.hpp"
#include "vimu/protocol/frame_formats.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::protocol::bus_load {

inline constexpr std::uint32_t kInfoPerSecond = 1;  // INFO cadence (all pages once a second)

enum class Stuffing : std::uint8_t { None, WorstCase };

// Classic base frame: SOF, 11-bit id, RTR, IDE, r0, DLC, data, CRC-15, CRC delimiter,
// ACK slot and delimiter, EOF (7) and intermission (3): 47 + 8n bits. Stuff bits can be
// inserted in the 34 + 8n bits from SOF to the end of the CRC: at most (33 + 8n) / 4.
constexpr std::uint32_t classic_frame_bits(std::uint32_t data_bytes, Stuffing stuffing) {
  const std::uint32_t bits = 47U + 8U * data_bytes;
  return stuffing == Stuffing::WorstCase ? bits + (33U + 8U * data_bytes) / 4U : bits;
}

// CAN FD frame with bit-rate switch: the arbitration phase (SOF, id, RRS, IDE, FDF, res,
// BRS) and the ACK/EOF/intermission (12) run at the nominal rate; ESI, DLC, data, stuff
// count (4), CRC-17/21 with its fixed stuff bits and the CRC delimiter at the data rate.
struct FdBits {
  std::uint32_t nominal;
  std::uint32_t data;
};
constexpr FdBits fd_frame_bits(std::uint32_t data_bytes, Stuffing stuffing) {
  const std::uint32_t crc_bits = data_bytes <= 16 ? 17U : 21U;
  const std::uint32_t fixed_stuff = (4U + crc_bits + 3U) / 4U;
  FdBits bits{17U + 12U, 1U + 4U + 8U * data_bytes + 4U + crc_bits + fixed_stuff + 1U};
  if (stuffing == Stuffing::WorstCase) {
    bits.nominal += 16U / 4U;
    bits.data += (5U + 8U * data_bytes) / 4U;
  }
  return bits;
}

constexpr std::uint64_t bits_time_ns(std::uint64_t bits, std::uint64_t bit_rate) {
  return (bits * 1000000000ULL + bit_rate - 1U) / bit_rate;
}

// Fraction of bus time (ppm) used by one node streaming at `rate_hz` on classic CAN.
constexpr std::uint64_t classic_load_ppm(std::uint32_t rate_hz, std::uint32_t bit_rate, Stuffing stuffing) {
  constexpr FrameFormatRow kClassic = frame_format(FrameFormat::Classic);
  const std::uint64_t frames_per_second = std::uint64_t{rate_hz} * kClassic.frames_per_sample + kInfoPerSecond * kClassic.info_frames;
  return frames_per_second * bits_time_ns(classic_frame_bits(kClassic.sample_frame_bytes, stuffing), bit_rate) / 1000U;
}

constexpr std::uint64_t fd_frame_time_ns(std::uint32_t data_bytes, std::uint32_t nominal_rate, std::uint32_t data_rate, Stuffing stuffing) {
  const FdBits bits = fd_frame_bits(data_bytes, stuffing);
  return bits_time_ns(bits.nominal, nominal_rate) + bits_time_ns(bits.data, data_rate);
}

constexpr std::uint64_t fd_load_ppm(std::uint32_t rate_hz, std::uint32_t nominal_rate, std::uint32_t data_rate, Stuffing stuffing) {
  const std::uint64_t ns_per_second =
      std::uint64_t{rate_hz} * fd_frame_time_ns(frame_format(FrameFormat::Fd).sample_frame_bytes, nominal_rate, data_rate, stuffing) +
      kInfoPerSecond * fd_frame_time_ns(fd::kInfoLength, nominal_rate, data_rate, stuffing);
  return ns_per_second / 1000U;
}

// Serial 8N1: 10 bit times per byte; a sample packet is the COBS-encoded id + FD frame plus
// its delimiter (COBS adds exactly one byte for packets under 254 bytes).
constexpr std::uint32_t serial_packet_bytes(std::uint32_t data_bytes) {
  return static_cast<std::uint32_t>(cobs::max_encoded_size(serial::kIdBytes + data_bytes)) + 1U;
}
constexpr std::uint64_t serial_load_ppm(std::uint32_t rate_hz, std::uint32_t baud) {
  const std::uint64_t bits_per_second =
      10ULL * (std::uint64_t{rate_hz} * serial_packet_bytes(fd::kSampleLength) + kInfoPerSecond * serial_packet_bytes(fd::kInfoLength));
  return bits_per_second * 1000000U / baud;
}

static_assert(classic_frame_bits(8, Stuffing::None) == 111);
static_assert(classic_frame_bits(8, Stuffing::WorstCase) == 135);

}  // namespace vimu::protocol::bus_load
