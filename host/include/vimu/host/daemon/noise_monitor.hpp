#pragma once
// The online noise estimate of one node. Every sample goes, as the wire's own integers
// (values / quantum, exact: the quantum is the wire LSB of the node, full scale / 2^15 on
// classic CAN, / 2^31 on CAN FD and serial), through
//   gaps (lost samples, a restart: the series is split there, as `vimu allan --gaps split`)
//   -> [the residual against a reference motion, when one is given]
//   -> the still detector (host/motion; with a reference every sample counts as still)
//   -> a segmented Allan estimator per axis (still runs only, merged).
// The white noise from differences runs on every sample. Fits take a good part of a second
// for six axes, so they run from a snapshot (FitScheduler).
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/noise_fit.hpp"
#include "vimu/host/allan/segmented_allan.hpp"
#include "vimu/host/daemon/status.hpp"
#include "vimu/host/motion/difference_noise.hpp"
#include "vimu/host/motion/noise_source.hpp"
#include "vimu/host/motion/reference_imu.hpp"
#include "vimu/host/motion/still_detector.hpp"

namespace vimu::host::daemon {

struct NoiseSnapshot {
  std::uint8_t node = 0;
  double tau0_s = 0;
  std::array<double, kChannels> quantum{};
  std::array<std::vector<allan::LevelEstimate>, kChannels> levels;  // still runs only (empty: none yet)
  std::array<std::vector<allan::BlockSeries>, kChannels> blocks;
};
using ChannelFits = std::array<allan::FitResult, kChannels>;

// The still/moving split so far, for the status.
struct MotionCounts {
  double still_s = 0, moving_s = 0;
  bool moving_now = false;
  std::uint64_t gaps = 0;               // lost samples or restarts: the series split there
  std::uint64_t outside_reference = 0;  // samples outside the reference's time range (skipped)
  bool reference = false;
};

class NoiseMonitor {
 public:
  using Quanta = std::array<double, kChannels>;  // SI units per integer step, per channel
  // `reference`: the true motion (times on the sensor clock), or null; `detect`: find the
  // still periods (false: every sample is still, a sensor known to be static).
  NoiseMonitor(Quanta quanta, double rate_hz = 200, std::shared_ptr<motion::GrowingReference> reference = nullptr, bool detect = true);
  // One sample in SI units at its sensor time, with its stream epoch (a restart changes it).
  void add(const std::array<double, kChannels>& values, std::int64_t sensor_time_ns, std::uint32_t epoch);
  std::uint64_t samples() const { return samples_; }
  NoiseSnapshot snapshot(std::uint8_t node, double tau0_s);
  static ChannelFits fit(const NoiseSnapshot& snapshot);
  void set_fits(ChannelFits fits) {
    fits_ = std::move(fits);
    fitted_ = true;
  }
  bool fitted() const { return fitted_; }
  const ChannelFits& fits() const { return fits_; }
  double quantum(std::size_t channel) const { return quanta_[channel]; }
  MotionCounts motion() const;
  motion::DifferenceNoiseEstimate differences(std::size_t channel) const;
  // Which estimate the channel's white noise comes from (motion::choose_white_source).
  motion::NoiseSource white_source(std::size_t channel) const;
  motion::NoiseSource white_source(std::size_t channel, const motion::DifferenceNoiseEstimate& differences) const;
  // The status form of a channel's fit: N, K, B with intervals and sources; NaN where not identified.
  ChannelNoise channel_noise(std::size_t channel) const;
  std::size_t state_bytes() const;

 private:
  Quanta quanta_;
  double rate_hz_;
  std::shared_ptr<motion::GrowingReference> reference_;
  // With a reference: samples wait here until it covers them (a truth file written as the
  // sensor runs is a little behind); at most kMaxPendingS of them, the oldest then dropped.
  struct Pending {
    std::array<double, kChannels> values;
    std::int64_t time_ns;
    bool gap_before;
  };
  static constexpr double kMaxPendingS = 10;
  std::deque<Pending> pending_;
  void analyse_residual(const Pending& sample);
  allan::SegmentedAllan allan_;
  motion::StillDetector detector_;
  std::array<double, kChannels> first_{};
  bool have_first_ = false;
  std::array<std::int64_t, kChannels> integers_{};
  std::uint64_t samples_ = 0, gaps_ = 0, outside_reference_ = 0;
  bool have_last_ = false, outside_now_ = false;
  std::int64_t last_time_ns_ = 0;
  std::uint32_t last_epoch_ = 0;
  ChannelFits fits_{};
  bool fitted_ = false;
};

}  // namespace vimu::host::daemon
