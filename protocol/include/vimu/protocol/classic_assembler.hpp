#pragma once
// Assembles one node's classic frames into stream events. Every frame is checked (CRC,
// identity, layout); RATE and ACCEL with one counter form a group, and the TIME frame whose
// sample check matches an open group's RATE and ACCEL completes it: the sample is emitted the
// moment it is complete. A TIME that matches no group is Corrupted when its own RATE and ACCEL
// (the newest open group) were there to check it against, Stale when it matches the last stale RATE and ACCEL (a
// frozen counter); otherwise (its RATE or ACCEL is missing) it waits: a sender's frames can reach
// a receiver out of order (a virtual CAN interface on a multi-core machine delivers each frame
// from the core that sent it), and the RATE or ACCEL that arrives within kCloseAfterFrames of
// the node's data frames and pairs with it under its sample check completes the sample. A TIME
// that waits in vain leaves as a Rejected event, Unverified. The assembler does
// not judge the sequence (host/stream does); it only groups what arrives together:
// - a group is open until it completes, or until kCloseAfterFrames of the node's data frames
//   went by without one joining it: then it is emitted as a fragment (a frame of a sample
//   that lost the others, or a frame whose counter was corrupted);
// - when a group completes, the groups opened before it are emitted first (as fragments),
//   so events come out in the order their first frames arrived;
// - a frame repeating the last frame of its kind (same counter) is a duplicate (same bytes)
//   or stale (different bytes: the sender's counter is frozen); a frame that lands on a
//   filled slot of an open group splits it (the older frames become a fragment).
#include <array>
#include <cstddef>
#include <cstdint>

#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/counters.hpp"
#include "vimu/protocol/stream_event.hpp"

namespace vimu::protocol::classic {

class Assembler {
 public:
  static constexpr std::size_t kOpenGroups = 4;
  static constexpr std::uint8_t kCloseAfterFrames = 4;
  static constexpr std::size_t kHeldTimes = 2;  // TIME frames waiting for their RATE or ACCEL
  // One push can close every open group, split one and complete one, release every held
  // TIME, besides an INFO event.
  static constexpr std::size_t kEventQueue = kOpenGroups + kHeldTimes + 4;

  explicit Assembler(std::uint8_t node, std::uint16_t bus_base = kDefaultBusBaseId);

  // The frame-level verdict: anything but Accepted is final; Accepted frames were taken in
  // and get their final verdict from the stream guard (a held TIME: from a Rejected event).
  FrameVerdict push(const CanFrame& frame);
  bool pop(StreamEvent& out) { return events_.pop(out); }
  void finish();  // end of stream: release the held TIME frames, emit the open groups as fragments
  std::uint64_t event_overflow() const { return event_overflow_; }
  std::uint8_t node() const { return node_; }

 private:
  struct Group {
    bool open = false;
    std::uint8_t counter = 0;
    std::uint8_t present = 0;                             // kind_bit per frame kind
    std::uint8_t idle = 0;                                // node data frames since one joined
    std::uint64_t opened = 0;                             // sequence number of its first frame (arrival order)
    std::array<std::uint8_t, kFrameLength> rate_bytes{};  // for TIME's sample check
    std::array<std::uint8_t, kFrameLength> accel_bytes{};
    std::uint32_t time_us = 0;
    std::int16_t temperature_q4 = 0;
    std::uint8_t status = 0;
  };
  struct HeldTime {
    bool held = false;
    std::uint8_t idle = 0;  // node data frames since it arrived
    std::uint64_t arrived = 0;
    CanFrame frame{};
  };
  struct LastFrame {
    bool seen = false;
    std::uint8_t counter = 0;
    std::array<std::uint8_t, kFrameLength> bytes{};
  };
  static constexpr std::uint8_t kPairMask = kind_bit(FrameKind::Rate) | kind_bit(FrameKind::Accel);  // waiting for its TIME
  static constexpr std::uint8_t kCompleteMask = kPairMask | kind_bit(FrameKind::Time);

  static void remember(LastFrame& slot, std::uint8_t counter, const CanFrame& frame);
  FrameVerdict repeat_verdict(const CanFrame& frame, FrameKind kind, std::uint8_t counter) const;
  FrameVerdict push_time(const CanFrame& frame);
  Group* bind_time(const CanFrame& frame, bool& own_pair_waiting);
  Group* find_open(std::uint8_t counter);
  Group& open_group(std::uint8_t counter);
  void fill(Group& group, const CanFrame& frame, FrameKind kind);
  void age_groups(const Group* joined);
  void close_opened_before(std::uint64_t opened);
  void emit_fragment(Group& group);
  void emit_sample(Group& group);
  void emit(const StreamEvent& event);
  HeldTime* oldest_held();
  void hold_time(const CanFrame& frame);
  void complete_with_held(Group& group);
  void age_held();
  void release(HeldTime& held);

  std::uint8_t node_;
  std::uint16_t bus_base_;
  std::array<Group, kOpenGroups> groups_{};
  std::array<LastFrame, kClassicKindCount> last_{};
  std::array<LastFrame, 2> stale_{};  // the last stale RATE and ACCEL (seen: not yet matched)
  std::array<HeldTime, kHeldTimes> held_{};
  std::uint64_t frames_in_ = 0;
  std::uint64_t event_overflow_ = 0;
  FixedQueue<StreamEvent, kEventQueue> events_{};
};

}  // namespace vimu::protocol::classic
