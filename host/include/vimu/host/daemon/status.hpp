#pragma once
// What the daemon knows, once per status cadence: one NodeStatus per node that sent
// samples, the link's own counters, and the alarm events of this cadence. Every sink (JSON
// lines, live view, metrics) renders this one structure, so they agree and each sees every node.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace vimu::host::daemon {

inline constexpr std::size_t kChannels = 6;
inline constexpr const char* kChannelNames[kChannels] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};
inline constexpr bool channel_is_gyro(std::size_t channel) { return channel < 3; }

struct TermStatus {
  bool identified = false;
  double estimate = std::numeric_limits<double>::quiet_NaN();  // NaN when unidentified
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();  // an upper bound even when unidentified, if any
  const char* source = "none";                             // the estimate: still (full fit) | moving (differences) | reference | none
};
struct ChannelNoise {
  TermStatus white;             // N
  TermStatus random_walk;       // K
  TermStatus bias_instability;  // B
};

struct AlarmState {
  std::string rule;  // as given, e.g. "gyro_n>0.02"
  bool active = false;
  std::uint64_t raised = 0;
  double value = std::numeric_limits<double>::quiet_NaN();  // NaN: not known yet for this node
};

struct NodeStatus {
  std::uint8_t node = 0;
  std::uint64_t samples = 0;
  std::uint64_t samples_last_interval = 0;  // the rate over the last status interval
  double interval_s = 0;                    // host clock
  double sensor_interval_s = 0;             // the sensor time those samples advanced (0: unknown, a restart)
  std::uint64_t lost = 0, incomplete = 0, startup_partial = 0;
  std::uint64_t corrupted = 0, misrouted = 0, bad_length = 0, bad_layout = 0, duplicate = 0, stale = 0, reordered = 0, implausible = 0,
                unverified = 0;
  std::uint64_t restarts = 0, resyncs = 0, info_changes = 0;
  std::uint32_t epoch = 0;
  std::string stream_state;  // searching | locked | confirming
  std::uint64_t samples_without_scale = 0;
  std::uint64_t samples_held = 0;
  // Clock.
  bool clock_valid = false;
  double drift_ppm = 0;
  double drift_half_width_ppm = std::numeric_limits<double>::infinity();
  std::uint64_t burst_samples = 0;
  std::uint64_t receive_steps = 0;
  std::int64_t receive_step_total_ns = 0;
  double latency_above_minimum_p50_us = 0, latency_above_minimum_p99_us = 0;
  // Plausibility of the values (signal_checks.hpp).
  std::array<std::uint64_t, kChannels> repeats{}, spikes{};
  std::uint64_t late_episodes = 0, late_samples = 0;
  // Integration.
  bool integrating = false;
  double gravity_m_s2 = 0;
  std::string gravity_source;
  // Still or moving (host/motion), and the noise (after the first fit).
  bool moving = false;
  double still_s = 0, moving_s = 0;
  std::uint64_t noise_gaps = 0;
  bool noise_reference = false;
  std::uint64_t outside_reference = 0;
  bool noise_fitted = false;
  std::array<ChannelNoise, kChannels> noise{};
  std::vector<AlarmState> alarms;
};

struct LinkStatus {
  std::string interface;
  std::uint64_t reconnects = 0, hangups = 0, error_frames = 0, interface_down = 0, torn_lines = 0;
  std::uint64_t remote_frames = 0;
};

struct AlarmEvent {
  std::int64_t time_ns = 0;
  std::uint8_t node = 0;
  bool raised = true;  // false: cleared
  std::string rule;
  double value = 0;
  double threshold = 0;
};

// The node's sample rate over the last status interval on its own clock (a replay at any pace
// shows the sensor's rate), or on the host clock where the sensor time gives none.
inline double sample_rate_hz(const NodeStatus& n) {
  if (n.sensor_interval_s > 0) return static_cast<double>(n.samples_last_interval) / n.sensor_interval_s;
  return n.interval_s > 0 ? static_cast<double>(n.samples_last_interval) / n.interval_s : 0.0;
}
// Samples per second as they arrived (host clock): the replay's pace, or a live link's.
inline double arrival_rate_hz(const NodeStatus& n) {
  return n.interval_s > 0 ? static_cast<double>(n.samples_last_interval) / n.interval_s : 0.0;
}

struct HostStatus {
  std::int64_t time_ns = 0;  // CLOCK_REALTIME
  std::uint64_t frames = 0;
  LinkStatus link;
  std::vector<NodeStatus> nodes;   // ascending node id
  std::vector<AlarmEvent> events;  // raised or cleared since the last status
  bool final = false;              // the last status, at exit
};

// A consumer of the status; the daemon calls every sink once per cadence.
class StatusSink {
 public:
  virtual ~StatusSink() = default;
  virtual void publish(const HostStatus& status) = 0;
};

}  // namespace vimu::host::daemon
