#pragma once
// One node's work after the receiver: durable logs (EuRoC imu CSV, the integrated
// trajectory in TUM format and, with a reference, the truth at each sample: both stamped with
// the aligned host time, one time base for evo), plausibility counters, receive latency,
// strapdown integration (from a static alignment or a given initial state, with the node's
// gravity) and the online noise estimate. Made by HostDaemon when the node's first sample arrives.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vimu/host/daemon/latency_histogram.hpp"
#include "vimu/host/daemon/noise_monitor.hpp"
#include "vimu/host/integration/strapdown.hpp"
#include "vimu/host/logging/durable_log.hpp"
#include "vimu/host/logging/ros2_bag.hpp"
#include "vimu/host/receiver.hpp"
#include "vimu/host/signal_checks.hpp"

namespace vimu::host::daemon {

// The world's gravity for a node's integration, and where the number came from.
struct Gravity {
  double m_s2 = 9.80665;
  std::string source = "standard";
  bool measure_at_alignment = false;  // use |mean specific force| of the static alignment
};

struct PipelineSettings {
  std::string log_dir;  // empty: no files
  std::int64_t sync_interval_ns = 1'000'000'000;
  integration::Method method = integration::Method::Rk4;
  std::int64_t align_ns = 1'000'000'000;
  std::optional<integration::NavState> initial_state;  // else a static alignment
  std::string initial_state_source;                    // for the trajectory header
  SignalChecks::Options checks;
  // The noise monitor: the true motion (residual analysis), or null; find still periods.
  std::shared_ptr<motion::GrowingReference> reference;
  bool detect_still = true;
  // A ROS 2 bag shared by every node (vimu host --mcap): /imuN (sensor_msgs/Imu) and
  // /imuN/pose (the integrated PoseStamped), stamped with the aligned host time; or null.
  std::shared_ptr<logging::Ros2Bag> bag;
};

class NodePipeline {
 public:
  // `quanta`: the node's wire LSB per channel in SI units (NoiseMonitor); `rate_hz` its output rate.
  NodePipeline(std::uint8_t node, const PipelineSettings& settings, Gravity gravity, NoiseMonitor::Quanta quanta, double rate_hz = 200);
  NodePipeline(const NodePipeline&) = delete;
  NodePipeline& operator=(const NodePipeline&) = delete;

  void add(const ImuSample& sample);
  void sync(std::int64_t now_ns, bool force);  // the logs' fsync cadence
  void close();

  std::uint8_t node() const { return node_; }
  std::uint64_t samples() const { return samples_; }
  const SignalChecks& checks() const { return checks_; }
  const LatencyHistogram& latency() const { return latency_; }
  NoiseMonitor& noise() { return noise_; }
  const NoiseMonitor& noise() const { return noise_; }
  const Gravity& gravity() const { return gravity_; }
  // The integrated state, once integrating (after the alignment or from the initial state).
  const integration::NavState* state() const { return integrator_ ? &integrator_->state() : nullptr; }
  std::string imu_log_path() const { return imu_csv_ ? imu_csv_->path() : std::string(); }
  std::string trajectory_log_path() const { return trajectory_ ? trajectory_->path() : std::string(); }
  std::string truth_log_path() const { return truth_ ? truth_->path() : std::string(); }

 private:
  void start_integration(const ImuSample& sample);

  std::uint8_t node_;
  const PipelineSettings& settings_;
  Gravity gravity_;
  std::unique_ptr<logging::DurableLog> imu_csv_, trajectory_, truth_;
  std::uint16_t bag_imu_ = 0, bag_pose_ = 0;
  std::uint64_t samples_ = 0;
  SignalChecks checks_;
  LatencyHistogram latency_;
  NoiseMonitor noise_;
  std::vector<integration::ImuValue> alignment_;
  std::int64_t alignment_start_ns_ = 0;
  std::optional<integration::SampledIntegrator> integrator_;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
};

}  // namespace vimu::host::daemon
