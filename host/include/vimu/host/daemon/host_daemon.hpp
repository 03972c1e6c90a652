#pragma once
// The receiving daemon as a library (what `vimu host` wires to a link): frames in, and per
// node the pipeline receive -> verify -> align clock -> integrate -> log -> noise monitor;
// a fit scheduler; and once per status cadence a HostStatus for every sink (status JSON,
// live view, metrics), with the alarms evaluated per node. No link, no thread of its own
// besides the fits, no clock of its own: the caller passes the times.
//
//   vimu::host::daemon::HostDaemon daemon(settings);
//   daemon.add_sink(&my_sink);
//   for each frame: daemon.push(frame, receive_time_ns);
//   now and then:   daemon.tick(monotonic_ns, realtime_ns, link_status);
//   at the end:     daemon.finish(monotonic_ns, realtime_ns, link_status);
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vimu/host/daemon/alarms.hpp"
#include "vimu/host/daemon/fit_scheduler.hpp"
#include "vimu/host/daemon/node_pipeline.hpp"
#include "vimu/host/daemon/status.hpp"
#include "vimu/host/logging/durable_log.hpp"
#include "vimu/host/receiver.hpp"

namespace vimu::host::daemon {

struct DaemonSettings {
  Receiver::Options receiver;
  PipelineSettings pipeline;
  // The gravity of a node's world, asked when its first sample arrives (with its INFO, if
  // known). Unset: standard gravity.
  std::function<Gravity(std::uint8_t node, const protocol::DeviceInfo* info)> gravity_for;
  std::int64_t status_interval_ns = 1'000'000'000;
  std::int64_t refit_interval_ns = 10'000'000'000;
  std::uint64_t min_fit_samples = 1000;
  // frames.log in pipeline.log_dir: one line per frame as this function writes it (a
  // candump -L formatter from drivers/); unset: no frame log.
  std::function<std::string(const protocol::CanFrame& frame, std::int64_t receive_time_ns)> frame_log_line;
  std::vector<AlarmRule> alarms;
};

class HostDaemon {
 public:
  /// The whole `vimu host` pipeline for one bus, in-process. With settings.pipeline.log_dir
  /// (an existing folder the caller has checked is free) it writes frames.log there at once,
  /// and each node's logs when its first sample arrives. Throws std::runtime_error naming the
  /// file when a log cannot be created.
  explicit HostDaemon(DaemonSettings settings);
  HostDaemon(const HostDaemon&) = delete;
  HostDaemon& operator=(const HostDaemon&) = delete;
  ~HostDaemon();

  /// A sink given every status (tick(), finish()); not owned, must outlive the daemon.
  void add_sink(StatusSink* sink) { sinks_.push_back(sink); }
  /// One frame and its receive time (CLOCK_REALTIME ns), as Receiver::push. Each sample it
  /// completes goes through its node's pipeline (integration, noise monitor) and its log lines
  /// into memory, written by tick() and finish(). Cost: O(1) per frame and sample; memory per
  /// node bounded by the noise monitor's estimators and one sync interval of log lines.
  void push(const protocol::CanFrame& frame, std::int64_t receive_time_ns);
  /// Runs what is due at these times: log syncs, noise fits (started on a worker thread at
  /// most every refit_interval_ns, collected when done), a status for the sinks every
  /// status_interval_ns with the alarms evaluated. Call it often (e.g. every 10-100 ms).
  /// Throws std::runtime_error naming the file when a log write fails (a full disk, a file-size
  /// limit); the file then ends at its last whole line.
  void tick(std::int64_t monotonic_ns, std::int64_t realtime_ns, const LinkStatus& link);
  /// End of stream: held samples out, a last fit (synchronous), the final status, logs closed
  /// and synced. Push no frame after it. Throws as tick() does.
  void finish(std::int64_t monotonic_ns, std::int64_t realtime_ns, const LinkStatus& link);

  /// Every node's status at `realtime_ns` (alarms not evaluated). Cost: O(nodes).
  HostStatus status(std::int64_t realtime_ns, const LinkStatus& link) const;
  const Receiver& receiver() const { return receiver_; }
  /// The node's pipeline; nullptr until its first sample. `node` below protocol::kMaxNodes.
  const NodePipeline* pipeline(std::uint8_t node) const { return pipelines_[node].get(); }
  /// Frames pushed so far, every node and verdict.
  std::uint64_t frames() const { return frames_; }
  const DaemonSettings& settings() const { return settings_; }
  /// Nodes (bit n: node n) whose samples came without their INFO yet (the caller reports it once).
  std::uint16_t nodes_waiting_for_info() const;

 private:
  void on_sample(const ImuSample& sample);
  void refit(bool synchronous);
  void take_fits(bool wait);
  void publish(std::int64_t realtime_ns, const LinkStatus& link, bool final);
  NodeStatus node_status(std::uint8_t node, double interval_s) const;

  DaemonSettings settings_;
  std::array<std::unique_ptr<NodePipeline>, protocol::kMaxNodes> pipelines_{};
  std::array<std::uint64_t, protocol::kMaxNodes> samples_at_last_status_{};
  std::array<std::int64_t, protocol::kMaxNodes> last_sensor_ns_{}, sensor_at_last_status_{};  // per node
  std::array<std::uint32_t, protocol::kMaxNodes> last_epoch_{}, epoch_at_last_status_{};
  std::unique_ptr<logging::DurableLog> frames_log_;
  std::int64_t last_bag_flush_ns_ = 0;
  Receiver receiver_;
  FitScheduler fits_;
  AlarmSet alarm_set_;
  std::vector<StatusSink*> sinks_;
  std::uint64_t frames_ = 0;
  bool started_ = false;
  std::int64_t next_status_ns_ = 0, next_refit_ns_ = 0, last_status_ns_ = 0;
};

}  // namespace vimu::host::daemon
