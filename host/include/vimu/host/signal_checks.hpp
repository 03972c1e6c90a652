#pragma once
// Plausibility counters on verified samples, for what frame checks cannot see (a sensor
// that sends well-formed frames with bad contents, or a link that holds frames back):
// - repeats: a sample whose value on an axis equals the previous sample's exactly (a stuck
//   axis; with 32-bit values and real noise an exact repeat is practically impossible;
//   16-bit classic values repeat by chance about once per thousand samples);
// - spikes: a sample that jumps away from both neighbours by more than spike_factor times
//   the typical sample-to-sample change, in opposite directions (an outlier; decided one
//   sample later);
// - late episodes: runs of samples received more than late_ns after the clock model's
//   prediction (a delay spike and the catch-up behind it count once).
#include <array>
#include <cstdint>

#include "vimu/host/receiver.hpp"

namespace vimu::host {

struct SignalCheckCounts {
  std::array<std::uint64_t, 6> repeats{};  // gyro xyz, accel xyz
  std::array<std::uint64_t, 6> spikes{};
  std::uint64_t late_samples = 0;
  std::uint64_t late_episodes = 0;
};

class SignalChecks {
 public:
  struct Options {
    double spike_factor = 12;  // times the running mean |difference|
    std::int64_t late_ns = 10'000'000;
  };
  SignalChecks() : SignalChecks(Options{}) {}
  explicit SignalChecks(Options options) : options_(options) {}
  void add(const ImuSample& sample);
  const SignalCheckCounts& counts() const { return counts_; }

 private:
  Options options_;
  SignalCheckCounts counts_;
  std::uint64_t seen_ = 0;
  std::array<double, 6> previous_{}, before_previous_{};
  std::array<double, 6> mean_step_{};  // running mean of |x_k - x_{k-1}|
  bool late_ = false;
};

}  // namespace vimu::host
