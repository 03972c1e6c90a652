#pragma once
// How a receiver classifies one received frame. Exactly one verdict per frame; only
// Accepted frames carry data onward.
#include <cstdint>

namespace vimu::protocol {

enum class FrameVerdict : std::uint8_t {
  Accepted,     // CRC, layout and counter all good
  Foreign,      // not a vimu id of this bus/node: ignored, not an error
  BadLength,    // a vimu id with the wrong data length (or wrong classic/FD format)
  Corrupted,    // CRC does not match (and matches no other vimu id uniquely)
  Misrouted,    // CRC matches another vimu id: the frame belongs elsewhere
  BadLayout,    // CRC good but a reserved field or page number is not valid
  Duplicate,    // same counter and same bytes as the last accepted frame of its stream
  Stale,        // same counter, different bytes: the sender's counter is frozen
  Reordered,    // older than the stream it belongs to (behind samples already delivered)
  Implausible,  // CRC good, but the contents contradict the node's stream (counter, sensor time,
                // INFO, values): a corruption that passed the CRC by chance (host/stream)
  Unverified,   // a classic TIME frame whose sample lost its RATE or ACCEL frame: the sample
                // check it carries cannot be made
};
inline constexpr std::uint8_t kFrameVerdictCount = 11;

constexpr const char* frame_verdict_name(FrameVerdict verdict) {
  switch (verdict) {
    case FrameVerdict::Accepted:
      return "accepted";
    case FrameVerdict::Foreign:
      return "foreign";
    case FrameVerdict::BadLength:
      return "bad_length";
    case FrameVerdict::Corrupted:
      return "corrupted";
    case FrameVerdict::Misrouted:
      return "misrouted";
    case FrameVerdict::BadLayout:
      return "bad_layout";
    case FrameVerdict::Duplicate:
      return "duplicate";
    case FrameVerdict::Stale:
      return "stale";
    case FrameVerdict::Reordered:
      return "reordered";
    case FrameVerdict::Implausible:
      return "implausible";
    case FrameVerdict::Unverified:
      return "unverified";
  }
  return "?";
}

// Where a counter stands relative to the last accepted counter of its stream. The counter
// is modular (classic 8 bits, FD 32 bits): a forward step of 1..half-range is new data
// (step - 1 values were skipped), 0 is a repeat, anything else lies in the past.
enum class CounterStep : std::uint8_t { Next, Repeat, Backward };

template <typename Counter>
constexpr CounterStep classify_counter_step(Counter last, Counter now, Counter& forward_distance) {
  forward_distance = static_cast<Counter>(now - last);
  constexpr Counter kHalfRange = static_cast<Counter>(Counter{1} << (sizeof(Counter) * 8U - 1U));
  if (forward_distance == 0) return CounterStep::Repeat;
  if (forward_distance < kHalfRange) return CounterStep::Next;
  return CounterStep::Backward;
}

}  // namespace vimu::protocol
