#include "vimu/host/daemon/noise_monitor.hpp"

#include <cmath>

namespace vimu::host::daemon {
namespace {

TermStatus term_status(const allan::ParameterEstimate& p) {
  TermStatus t;
  t.identified = p.identified;
  if (p.identified) {
    t.estimate = p.estimate;
    t.low = p.low;
  }
  if (std::isfinite(p.high) && p.high > 0) t.high = p.high;
  return t;
}

}  // namespace

NoiseMonitor::NoiseMonitor(Quanta quanta) : quanta_(quanta), estimators_(kChannels) {}

void NoiseMonitor::add(const std::array<double, kChannels>& values) {
  if (!have_first_) {
    first_ = values;
    have_first_ = true;
  }
  for (std::size_t c = 0; c < kChannels; ++c) estimators_[c].push(std::llround((values[c] - first_[c]) / quanta_[c]));
}

NoiseSnapshot NoiseMonitor::snapshot(std::uint8_t node, double tau0_s) const {
  NoiseSnapshot s;
  s.node = node;
  s.tau0_s = tau0_s;
  s.quantum = quanta_;
  for (std::size_t c = 0; c < kChannels; ++c) {
    s.levels[c] = estimators_[c].estimates();
    s.blocks[c] = allan::block_series(estimators_[c].block_means(), quanta_[c]);
  }
  return s;
}

ChannelFits NoiseMonitor::fit(const NoiseSnapshot& snapshot) {
  ChannelFits fits;
  for (std::size_t c = 0; c < kChannels; ++c) {
    fits[c] = allan::fit_noise_model(snapshot.levels[c], {snapshot.blocks[c]}, snapshot.tau0_s, snapshot.quantum[c]);
  }
  return fits;
}

ChannelNoise NoiseMonitor::channel_noise(std::size_t channel) const {
  ChannelNoise n;
  if (!fitted_) return n;
  const auto& p = fits_[channel].parameters;
  n.white = term_status(p[allan::kWhite]);
  n.random_walk = term_status(p[allan::kRandomWalk]);
  n.bias_instability = term_status(p[allan::kBiasInstability]);
  return n;
}

}  // namespace vimu::host::daemon
