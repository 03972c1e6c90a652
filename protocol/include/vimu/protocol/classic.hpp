#pragma once
// Classic CAN 2.0A encoding: per sample a RATE, an ACCEL and a TIME frame (8 bytes each), and
// an INFO frame in three multiplexed pages. RATE, ACCEL and INFO start with CRC-8/SAE-J1850
// over (id low byte, id high byte, bytes 1..7), after AUTOSAR E2E profile 1, so a frame is
// bound to its identifier, and the 8-bit counter. TIME starts with the sample check: a
// CRC-16/M17 over the TIME id and all three frames, which binds TIME to the RATE and
// ACCEL of its own sample and adds 16 bits to the CRC-8 of each. Byte tables: protocol/README.md.
#include <array>
#include <cstdint>
#include <span>

#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/frame_check.hpp"
#include "vimu/protocol/ids.hpp"
#include "vimu/protocol/sample.hpp"

namespace vimu::protocol::classic {

inline constexpr std::uint8_t kFrameLength = 8;
inline constexpr std::uint8_t kFramesPerSample = 3;  // RATE, ACCEL, TIME
inline constexpr std::uint8_t kInfoPageCount = 3;

// Byte offsets of RATE, ACCEL and INFO.
inline constexpr std::uint8_t kCrcByte = 0;
inline constexpr std::uint8_t kCounterByte = 1;
// TIME: the sample check at bytes 0..1 (u16, little-endian); TIME carries no counter.
inline constexpr std::uint8_t kSampleCrcByte = 0;
// RATE / ACCEL: x, y, z int16 at bytes 2, 4, 6.
inline constexpr std::uint8_t kAxisByte[3] = {2, 4, 6};
// TIME: microseconds at bytes 2..5; bytes 6..7 hold temperature (bits 0..11, int12, 1/16 degC)
// and status (bits 12..15).
inline constexpr std::uint8_t kTimeByte = 2;
inline constexpr std::uint8_t kTemperatureStatusByte = 6;
inline constexpr unsigned kTemperatureBits = 12;
inline constexpr unsigned kTemperatureShiftFromQ8 = 4;  // Q8 (1/256) -> 1/16 degC
// INFO: byte 2 is the page number; pages are listed in README.md.
inline constexpr std::uint8_t kInfoPageByte = 2;

using SampleFrames = std::array<CanFrame, kFramesPerSample>;

std::uint8_t frame_crc(std::uint32_t id, const std::uint8_t* data);
// The sample check carried by TIME: CRC-16/M17 over the TIME id (low byte, high byte),
// RATE bytes 1..7, ACCEL bytes 1..7 and TIME bytes 2..7 (22 bytes; about 1,100 instructions on a
// Cortex-M4). `rate` and `accel` are the frames' data, `time` the TIME frame.
std::uint16_t sample_crc(const std::uint8_t* rate, const std::uint8_t* accel, const CanFrame& time);
std::uint16_t read_sample_crc(const CanFrame& time);

// Encoders: fill complete frames (id, length, data, CRC). A sample's frames go into any three
// consecutive frames (a SampleFrames, or a caller's larger list: no copy).
void encode_sample(const SampleRecord& sample, std::uint16_t bus_base, std::uint8_t node, std::span<CanFrame, kFramesPerSample> out);
void encode_info_page(const DeviceInfo& info, std::uint8_t page, std::uint8_t info_counter, std::uint16_t bus_base, std::uint8_t node,
                      CanFrame& out);

// Stateless checks of one frame: identity, length, CRC (with misroute search) and layout.
// Counter checks need history and live in the Assembler, as does TIME's check (it needs the
// RATE and ACCEL of its sample): a TIME frame of the right length is Accepted here, counter 0.
struct FrameCheck {
  FrameVerdict verdict = FrameVerdict::Foreign;
  std::uint8_t node = 0;
  FrameKind kind = FrameKind::Rate;
  std::uint8_t counter = 0;
  std::uint16_t intended_id = 0;  // for Misrouted: the id whose CRC the frame carries
};
FrameCheck check_frame(const CanFrame& frame, std::uint16_t bus_base);

// Field readers for frames that passed check_frame.
std::array<std::int16_t, 3> read_axes(const CanFrame& frame);
std::uint32_t read_time_us(const CanFrame& frame);
std::int16_t read_temperature_q4(const CanFrame& frame);  // sign-extended int12, 1/16 degC
std::uint8_t read_status(const CanFrame& frame);
std::uint8_t read_info_page(const CanFrame& frame);
// Merge one INFO page into `info`; returns the page's bit (1 << page).
std::uint8_t merge_info_page(const CanFrame& frame, DeviceInfo& info);

// The classic wire value of a Q31 quantity (top 16 bits, rounded, saturated) and back.
constexpr std::int16_t q31_to_wire(std::int32_t q31) { return round_shift_saturate16(q31, 16); }
constexpr std::int32_t wire_to_q31(std::int16_t wire) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::int32_t>(wire)) << 16U);
}

}  // namespace vimu::protocol::classic
