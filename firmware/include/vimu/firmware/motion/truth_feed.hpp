#pragma once
// A bounded single-producer / single-consumer ring of truth samples, for motion pushed in
// from outside (HIL, spline-derived IMU data). Lock-free: the producer owns `head_`, the
// consumer owns `tail_`; capacity is a compile-time parameter. No heap, no OS calls.
#include <array>
#include <atomic>
#include <cstddef>

#include "vimu/firmware/motion/truth.hpp"

namespace vimu::firmware {

template <std::size_t kCapacity>
class TruthFeed {
  static_assert(kCapacity >= 2 && (kCapacity & (kCapacity - 1)) == 0, "capacity must be a power of two");

 public:
  // Producer side. False when full (the sample is not stored).
  bool push(const TruthSample& sample) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == kCapacity) return false;
    slots_[head % kCapacity] = sample;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Consumer side. False when empty.
  bool pop(TruthSample& out) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail % kCapacity];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::size_t size() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  static constexpr std::size_t capacity() { return kCapacity; }

 private:
  std::array<TruthSample, kCapacity> slots_{};
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
};

}  // namespace vimu::firmware
