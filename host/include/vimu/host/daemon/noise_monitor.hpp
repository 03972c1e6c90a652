#pragma once
// The online noise estimate of one node: a streaming Allan estimator per axis, fed with the
// wire's own integers (values / quantum, exact: the quantum is the wire LSB of the node,
// full scale / 2^15 on classic CAN, / 2^31 on CAN FD and serial), and the latest fit. Fits
// take a good part of a second for six axes, so they run from a snapshot (FitScheduler).
#include <array>
#include <cstdint>
#include <vector>

#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/noise_fit.hpp"
#include "vimu/host/allan/streaming_allan.hpp"
#include "vimu/host/daemon/status.hpp"

namespace vimu::host::daemon {

struct NoiseSnapshot {
  std::uint8_t node = 0;
  double tau0_s = 0;
  std::array<double, kChannels> quantum{};
  std::array<std::vector<allan::LevelEstimate>, kChannels> levels;
  std::array<allan::BlockSeries, kChannels> blocks;
};
using ChannelFits = std::array<allan::FitResult, kChannels>;

class NoiseMonitor {
 public:
  using Quanta = std::array<double, kChannels>;  // SI units per integer step, per channel
  explicit NoiseMonitor(Quanta quanta);
  void add(const std::array<double, kChannels>& values);
  std::uint64_t samples() const { return estimators_[0].samples(); }
  NoiseSnapshot snapshot(std::uint8_t node, double tau0_s) const;
  static ChannelFits fit(const NoiseSnapshot& snapshot);
  void set_fits(ChannelFits fits) {
    fits_ = std::move(fits);
    fitted_ = true;
  }
  bool fitted() const { return fitted_; }
  const ChannelFits& fits() const { return fits_; }
  double quantum(std::size_t channel) const { return quanta_[channel]; }
  // The status form of a channel's fit: N, K, B with intervals; NaN where not identified.
  ChannelNoise channel_noise(std::size_t channel) const;

 private:
  Quanta quanta_;
  std::vector<allan::StreamingAllan> estimators_;
  std::array<double, kChannels> first_{};
  bool have_first_ = false;
  ChannelFits fits_{};
  bool fitted_ = false;
};

}  // namespace vimu::host::daemon
