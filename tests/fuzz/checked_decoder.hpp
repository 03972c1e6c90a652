#pragma once
// host::BusDecoder (assemblers and stream guards) under the invariants every input must keep;
// a violation traps, which libFuzzer reports as a crash:
// - after finish, every non-foreign frame has exactly one verdict;
// - every sample the guards count as complete was delivered (or counted without a scale);
// - per node and encoding, epochs never go back and sensor times increase within an epoch.
#include <array>
#include <cstdint>
#include <memory>

#include "vimu/host/bus_decoder.hpp"

namespace vimu::fuzz {

class CheckedDecoder {
 public:
  CheckedDecoder() {
    host::BusDecoder::Options options;
    protocol::DeviceInfo info;
    info.output_rate_hz = 200;
    info.gyro_full_scale_dps = 2000;
    info.accel_full_scale_g = 8;
    options.fallback_info = info;
    decoder_ = std::make_unique<host::BusDecoder>(options, [this](const host::DecodedSample& s) { check(s); });
  }
  void push(const protocol::CanFrame& frame, std::int64_t receive_time_ns) {
    ++pushed_;
    decoder_->push(frame, receive_time_ns);
  }
  void finish_and_check() {
    decoder_->finish();
    std::uint64_t verdicts = decoder_->foreign_frames(), complete = 0, without_scale = 0;
    for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
      verdicts += decoder_->classic_counters(node).total_frames() + decoder_->fd_counters(node).total_frames();
      complete += decoder_->classic_counters(node).samples_complete + decoder_->fd_counters(node).samples_complete;
      without_scale += decoder_->samples_without_scale(node);
    }
    if (verdicts != pushed_) __builtin_trap();
    if (complete != delivered_ + without_scale) __builtin_trap();
  }

 private:
  struct Last {
    bool seen = false;
    std::uint32_t epoch = 0;
    std::int64_t time_ns = 0;
  };
  void check(const host::DecodedSample& s) {
    ++delivered_;
    Last& last = last_[s.node][s.resolution == host::WireResolution::Classic16 ? 0 : 1];
    if (last.seen && (s.epoch < last.epoch || (s.epoch == last.epoch && s.sensor_time_ns <= last.time_ns))) __builtin_trap();
    last = {true, s.epoch, s.sensor_time_ns};
  }
  std::unique_ptr<host::BusDecoder> decoder_;
  std::uint64_t pushed_ = 0, delivered_ = 0;
  std::array<std::array<Last, 2>, protocol::kMaxNodes> last_{};
};

}  // namespace vimu::fuzz
