#pragma once
// What one node's frames become after the frame checks and assembly, before any judgement of
// the stream they belong to (host/stream/stream_guard.hpp judges): a whole sample, a
// fragment of one (classic: some of RATE, ACCEL, TIME with one counter), an INFO frame, or a
// frame whose verdict came after it was taken in (classic: a TIME that waited in vain for its
// RATE or ACCEL).
// Classic and CAN FD produce the same events, so one state machine serves both.
#include <cstdint>

#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/frame_check.hpp"
#include "vimu/protocol/ids.hpp"
#include "vimu/protocol/sample.hpp"

namespace vimu::protocol {

enum class StreamEventKind : std::uint8_t { Sample, Fragment, Info, Rejected };

struct StreamEvent {
  StreamEventKind kind = StreamEventKind::Sample;
  FrameFormat format = FrameFormat::Classic;      // classic: 8-bit counter, us time modulo 2^32; FD: 32 bits, ns
  std::uint8_t frames = 0;                        // frames that make up the event
  std::uint8_t present = 0;                       // bit (1 << FrameKind) per frame kind present
  std::uint32_t counter = 0;                      // as on the wire
  bool has_time = false;                          // a TIME frame (classic) or a whole FD sample is present
  std::uint64_t time_ns = 0;                      // sensor time as on the wire (classic: us * 1000)
  SampleRecord sample{};                          // Sample: the record (classic: values in Q31, low 16 bits zero)
  CanFrame frame{};                               // Info: the INFO frame (classic: one page)
  FrameVerdict verdict = FrameVerdict::Accepted;  // Rejected: the frame's final verdict
};

constexpr std::uint8_t kind_bit(FrameKind kind) { return static_cast<std::uint8_t>(1U << static_cast<std::uint8_t>(kind)); }

// Classic time field: microseconds modulo 2^32.
inline constexpr std::uint64_t kClassicTimeModulusNs = (std::uint64_t{1} << 32U) * 1000U;

}  // namespace vimu::protocol
