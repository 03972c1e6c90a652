#pragma once
// Fault injection for hardware-in-the-loop tests. Each fault is "KIND[:key=value,...]":
//   drop       the tick's sample frames are not sent                 -> receiver: sample lost
//   corrupt    bits=B bits flipped in each of frames=F (1) of the sample's frames (data + CRC)
//                                                                     -> receiver: corrupted frames
//   duplicate  the sample frames are sent twice                       -> receiver: duplicate frames
//   reorder    the sample frames go out after the next tick's         -> receiver: reordered frames
//   delay      ms=D: the tick's frames leave D ms late                -> receiver: an arrival gap
//   stuck      axis=A, length=L: the axis repeats the previous sample's value for L samples
//   outlier    axis=A, size=S: S (fraction of full scale) added once  -> receiver: a spike
//   frozen     length=L: L samples carry the previous sample's counter -> receiver: stale frames
// and when: rate=P (probability per sample), every=N (samples N, 2N, ...), at=K1;K2;...
// (sample indices). Axes: gyro_x gyro_y gyro_z accel_x accel_y accel_z. The draws come from
// the emulator seed, so the same seed and faults give the same frames. Counts are exact.
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "vimu/firmware/imu_emulator.hpp"

namespace vimu::boards::linux_board {

enum class FaultKind : std::uint8_t { Drop, Corrupt, Duplicate, Reorder, Delay, Stuck, Outlier, Frozen };
inline constexpr std::size_t kFaultKinds = 8;
const char* fault_kind_name(FaultKind kind);

struct FaultSpec {
  FaultKind kind = FaultKind::Drop;
  double rate = 0;                // per sample
  std::uint64_t every = 0;        // every N-th sample
  std::vector<std::uint64_t> at;  // these sample indices
  std::uint64_t length = 1;       // stuck, frozen: samples affected per event
  std::size_t axis = 0;           // stuck, outlier: 0..2 gyro, 3..5 accel
  double size_fs = 0.25;          // outlier: added value, fraction of full scale
  std::int64_t delay_ns = 5'000'000;
  unsigned bits = 1;    // corrupt: bits flipped per frame (1 is always caught by the CRC)
  unsigned frames = 1;  // corrupt: distinct sample frames corrupted (at most the sample's)
};

// Throws std::invalid_argument naming what is wrong.
FaultSpec parse_fault(std::string_view text);

struct FaultCounts {
  std::array<std::uint64_t, kFaultKinds> events{};   // injections started (corrupt: frames corrupted)
  std::array<std::uint64_t, kFaultKinds> samples{};  // samples affected (length for stuck/frozen)
  // Of the events, those no receiver can observe: a drop before the first or after the last
  // sent sample (nothing to count the loss against), a reorder of the last sample (drained in
  // order), an outlier on the first or last sample (a spike needs both neighbours), a
  // stuck/frozen run of one sample at the start (it holds its own value), a delay without
  // real-time pacing (no arrival time to be late against). Known only after drain().
  std::array<std::uint64_t, kFaultKinds> unobservable{};
};

// What one tick sends: frames in order, after waiting `delay_ns`.
struct TickFrames {
  static constexpr std::size_t kCapacity = 4 * firmware::StepOutput::kMaxFrames;
  std::array<protocol::CanFrame, kCapacity> frames{};
  std::size_t count = 0;
  std::int64_t delay_ns = 0;
  void push(const protocol::CanFrame& frame) {
    if (count < kCapacity) frames[count++] = frame;
  }
};

class FaultInjector {
 public:
  // `paced`: frames leave at their real times (a delay is observable only then).
  FaultInjector(std::vector<FaultSpec> faults, std::uint64_t seed, firmware::Encoding encoding, std::uint16_t bus_base, std::uint8_t node,
                bool paced = true);
  // Sample-level faults change out.sample (and its frames); then the frames to send now.
  void apply(std::uint64_t sample_index, firmware::StepOutput& out, TickFrames& now);
  // Frames still held back (a reorder on the last tick): send them at the end. Settles the
  // unobservable counts of the last samples.
  void drain(TickFrames& now);
  const FaultCounts& counts() const { return counts_; }
  bool empty() const { return faults_.empty(); }

 private:
  using FiredFaults = std::array<const FaultSpec*, kFaultKinds>;
  struct ValueFaults {
    bool changed = false;  // the sample differs from what the core made
    bool outlier = false;
  };
  struct FrameFault {
    bool drop = false, duplicate = false, reorder = false;
    unsigned corrupt_bits = 0;
    std::size_t corrupt_frames = 0;
  };

  bool triggers(std::size_t index, std::uint64_t sample_index);
  bool hold(std::size_t index, std::uint64_t sample_index, bool fire, firmware::StepOutput& out);
  ValueFaults apply_value_faults(std::uint64_t sample_index, firmware::StepOutput& out, FiredFaults& fired);
  FrameFault choose_frame_fault(const FiredFaults& fired, std::size_t sample_frames);
  void settle_drop(bool drop);
  void queue_frames(const firmware::StepOutput& out, std::size_t first_sample_frame, const FrameFault& fault, TickFrames& now);
  void encode_sample(firmware::StepOutput& out) const;
  // Flips `bits` distinct bits in each of `frames` distinct frames of frames[first, first + count).
  void corrupt(protocol::CanFrame* first, std::size_t count, std::size_t frames, unsigned bits);

  std::vector<FaultSpec> faults_;
  std::mt19937_64 random_;
  firmware::Encoding encoding_;
  std::uint16_t bus_base_;
  std::uint8_t node_;
  FaultCounts counts_;
  std::vector<std::uint64_t> active_until_;  // stuck/frozen: first sample after the event
  std::vector<std::int32_t> held_value_;     // stuck
  std::uint32_t frozen_counter_ = 0;
  std::uint32_t last_counter_ = 0;  // what the previous sample carried
  std::array<std::int32_t, 6> last_axes_{};
  std::vector<protocol::CanFrame> held_back_;  // reorder
  bool paced_ = true;
  bool any_sent_ = false;             // a sample has gone out (drops before it are unobservable)
  std::uint64_t trailing_drops_ = 0;  // drops since the last sent sample
  bool last_reordered_ = false;       // the latest sample was held back
  bool last_outlier_ = false;         // the latest sample carried an outlier
};

}  // namespace vimu::boards::linux_board
