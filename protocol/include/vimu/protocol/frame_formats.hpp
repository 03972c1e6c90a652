#pragma once
// The two CAN frame formats of a vimu stream as one table: what senders, receivers, fault
// injection and bus budgets read about a format instead of branching on it (the serial link
// carries the FD frames in COBS packets, serial.hpp). A format's encoder, checks and DBC
// signals are its own files (classic*.hpp, fd*.hpp); this row is what they have in common.
#include <array>
#include <cstddef>
#include <cstdint>

#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::protocol {

struct FrameFormatRow {
  FrameFormat format;
  const char* name;                 // as the tools print it
  std::uint8_t frames_per_sample;   // classic: RATE, ACCEL, TIME; FD: FD_SAMPLE
  std::uint8_t info_frames;         // the frames of one device description (classic: its pages)
  std::uint8_t counter_bits;        // the sample counter's width on the wire
  std::uint8_t value_bits;          // a gyro or accel value's width on the wire
  std::uint8_t sample_frame_bytes;  // data bytes of one sample frame
};

inline constexpr std::array<FrameFormatRow, 2> kFrameFormats{{
    {FrameFormat::Classic, "classic", classic::kFramesPerSample, classic::kInfoPageCount, 8, 16, classic::kFrameLength},
    {FrameFormat::Fd, "fd", 1, 1, 32, 32, fd::kSampleLength},
}};
static_assert(kFrameFormats[static_cast<std::size_t>(FrameFormat::Classic)].format == FrameFormat::Classic &&
                  kFrameFormats[static_cast<std::size_t>(FrameFormat::Fd)].format == FrameFormat::Fd,
              "a row's position is its format");

constexpr const FrameFormatRow& frame_format(FrameFormat format) { return kFrameFormats[static_cast<std::size_t>(format)]; }
// The sample counter wraps at this (2^counter_bits).
constexpr std::uint64_t counter_modulus(FrameFormat format) { return std::uint64_t{1} << frame_format(format).counter_bits; }

}  // namespace vimu::protocol
