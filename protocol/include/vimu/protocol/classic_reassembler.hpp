#pragma once
// Reassembles one node's classic frames into samples. Checks every frame (CRC, identity,
// counter per frame kind) and groups RATE/ACCEL/TIME by their shared 8-bit counter. A group
// is emitted the moment it is complete; older groups still open at that moment are closed
// as incomplete (frames on one bus from one sender arrive in order, so waiting gains
// nothing and would add latency). Counter gaps longer than the 8-bit range are resolved
// with the TIME frames once the output rate is known (from INFO or set_output_rate_hz).
#include <array>
#include <cstddef>
#include <cstdint>

#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/counters.hpp"
#include "vimu/protocol/sample.hpp"

namespace vimu::protocol::classic {

class Reassembler {
 public:
  static constexpr std::size_t kOpenGroups = 4;    // groups in reassembly at once
  static constexpr std::size_t kOutputQueue = 4;   // completed samples awaiting pop()
  static constexpr std::uint8_t kAllInfoPages = (1U << kInfoPageCount) - 1U;
  // This many consecutive frames from "the past" mean the sender jumped ahead by more than
  // half the counter range (an outage): the receiver resynchronizes to them.
  static constexpr std::uint8_t kResyncAfterBackwardFrames = 2 * kFramesPerSample;

  explicit Reassembler(std::uint8_t node, std::uint16_t bus_base = kDefaultBusBaseId);

  FrameVerdict push(const CanFrame& frame);
  bool pop(SampleRecord& out) { return output_.pop(out); }
  // End of stream: close the groups still open (as incomplete).
  void finish();

  bool has_info() const { return info_pages_ == kAllInfoPages; }
  const DeviceInfo& info() const { return info_; }
  // The rate used to resolve long gaps when no INFO has been seen (from a config).
  void set_output_rate_hz(std::uint16_t rate_hz) { configured_rate_hz_ = rate_hz; }
  const ReceiverCounters& counters() const { return counters_; }
  std::uint8_t node() const { return node_; }

 private:
  struct Stream {
    bool seen = false;
    std::uint8_t last_counter = 0;
    std::array<std::uint8_t, kFrameLength> last_bytes{};
  };
  struct Group {
    bool open = false;
    std::uint8_t counter = 0;
    std::uint8_t present = 0;  // bit per FrameKind (Rate, Accel, Time)
    std::array<std::int16_t, 3> gyro{};
    std::array<std::int16_t, 3> accel{};
    std::uint32_t time_us = 0;
    std::int16_t temperature_q4 = 0;
    std::uint8_t status = 0;
  };
  static constexpr std::uint8_t kCompleteMask = 0x07;

  FrameVerdict check_stream(Stream& stream, const CanFrame& frame, std::uint8_t counter) const;
  Group& group_for(std::uint8_t counter);
  void close_groups_before(std::uint8_t counter);
  void close(Group& group);
  std::uint8_t distance_from_reference(std::uint8_t counter) const {
    return static_cast<std::uint8_t>(counter - reference_);
  }
  std::uint64_t steps_since_reference(const Group& group) const;
  std::uint16_t rate_hz() const { return has_info() ? info_.output_rate_hz : configured_rate_hz_; }

  std::uint8_t node_;
  std::uint16_t bus_base_;
  std::array<Stream, kClassicKindCount> streams_{};
  std::array<Group, kOpenGroups> groups_{};
  bool reference_valid_ = false;
  bool any_emitted_ = false;
  std::uint8_t reference_ = 0;  // counter of the last closed group (or first counter - 1)
  bool resync_pending_ = false;
  std::uint8_t consecutive_backward_ = 0;
  bool reference_time_valid_ = false;
  std::uint32_t reference_time_us_ = 0;
  DeviceInfo info_{};
  std::uint8_t info_pages_ = 0;
  std::uint16_t configured_rate_hz_ = 0;
  ReceiverCounters counters_{};
  FixedQueue<SampleRecord, kOutputQueue> output_{};
};

}  // namespace vimu::protocol::classic
