#pragma once
// The online noise estimate of one node: a streaming Allan estimator per axis (values as
// integers of `quantum` SI units relative to the first sample), and the latest fit. Fits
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
  double quantum = 0;
  std::array<std::vector<allan::LevelEstimate>, kChannels> levels;
  std::array<allan::BlockSeries, kChannels> blocks;
};
using ChannelFits = std::array<allan::FitResult, kChannels>;

class NoiseMonitor {
 public:
  explicit NoiseMonitor(double quantum = 1.0 / (1 << 24));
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
  double quantum() const { return quantum_; }
  // The status form of a channel's fit: N, K, B with intervals; NaN where not identified.
  ChannelNoise channel_noise(std::size_t channel) const;

 private:
  double quantum_;
  std::vector<allan::StreamingAllan> estimators_;
  std::array<double, kChannels> first_{};
  bool have_first_ = false;
  ChannelFits fits_{};
  bool fitted_ = false;
};

}  // namespace vimu::host::daemon
