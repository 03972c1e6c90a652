#pragma once
// What a receiver counts. Every frame gets exactly one verdict; every sample number the
// sender used ends up in exactly one of complete, incomplete, lost or startup_partial (the
// sample numbers of a stream that ended unseen, before a restart or a resync, are unknown
// and counted in none). Filled by host/stream's StreamGuard.
#include <array>
#include <cstdint>

#include "vimu/protocol/frame_check.hpp"

namespace vimu::protocol {

struct ReceiverCounters {
  std::array<std::uint64_t, kFrameVerdictCount> frames{};  // indexed by FrameVerdict
  std::uint64_t samples_complete = 0;
  std::uint64_t samples_incomplete = 0;  // some but not all of a sample's frames arrived
  std::uint64_t samples_lost = 0;        // sample numbers of which no frame arrived
  std::uint64_t startup_partial = 0;     // the receiver started in the middle of a sample
  std::uint64_t output_overflow = 0;     // assembled events dropped because nobody popped them
  std::uint64_t resyncs = 0;             // the stream jumped ahead inconsistently (counter and time disagree)
  std::uint64_t restarts = 0;            // the sender restarted: counter and sensor time went back (new epoch)
  std::uint64_t info_changes = 0;        // a changed INFO adopted (confirmed by a repeat, or with a restart)

  std::uint64_t frames_with(FrameVerdict verdict) const { return frames[static_cast<std::uint8_t>(verdict)]; }
  void count(FrameVerdict verdict) { ++frames[static_cast<std::uint8_t>(verdict)]; }
  std::uint64_t total_frames() const {
    std::uint64_t total = 0;
    for (std::uint64_t count : frames) total += count;
    return total;
  }
};

// A fixed-capacity FIFO; push on a full queue drops the oldest element and reports it.
template <typename T, std::size_t kCapacity>
class FixedQueue {
 public:
  static_assert(kCapacity > 0);
  bool push_overwriting(const T& value) {
    const bool overflowed = size_ == kCapacity;
    if (overflowed) pop_front_unchecked();
    items_[(head_ + size_) % kCapacity] = value;
    ++size_;
    return !overflowed;
  }
  bool pop(T& out) {
    if (size_ == 0) return false;
    out = items_[head_];
    pop_front_unchecked();
    return true;
  }
  std::size_t size() const { return size_; }
  static constexpr std::size_t capacity() { return kCapacity; }

 private:
  void pop_front_unchecked() {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  std::array<T, kCapacity> items_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace vimu::protocol
