#include "vimu/host/daemon/host_daemon.hpp"

#include <algorithm>
#include <cmath>

namespace vimu::host::daemon {

HostDaemon::HostDaemon(DaemonSettings settings)
    : settings_(std::move(settings)),
      receiver_(settings_.receiver, [this](const ImuSample& sample) { on_sample(sample); }),
      alarm_set_(settings_.alarms) {
  if (settings_.frame_log_line && !settings_.pipeline.log_dir.empty()) {
    frames_log_ = std::make_unique<logging::DurableLog>(settings_.pipeline.log_dir + "/frames.log", settings_.pipeline.sync_interval_ns);
  }
}

HostDaemon::~HostDaemon() = default;

void HostDaemon::on_sample(const ImuSample& sample) {
  std::unique_ptr<NodePipeline>& pipeline = pipelines_[sample.node];
  if (!pipeline) {
    const protocol::DeviceInfo* info = receiver_.decoder().info(sample.node);
    Gravity gravity;
    if (settings_.gravity_for) gravity = settings_.gravity_for(sample.node, info);
    // The Allan estimators take the wire's integers: its LSB per channel (samples come only
    // once a scale is known, so info is set here).
    const unsigned bits = sample.resolution == WireResolution::Classic16 ? 16U : 32U;
    NoiseMonitor::Quanta quanta{};
    for (std::size_t c = 0; c < kChannels; ++c) {
      quanta[c] = info == nullptr ? 1.0 / (1 << 24) : c < 3 ? gyro_lsb_rad_s(*info, bits) : accel_lsb_m_s2(*info, bits);
    }
    const double rate_hz = info != nullptr && info->output_rate_hz > 0 ? info->output_rate_hz : 200.0;
    pipeline = std::make_unique<NodePipeline>(sample.node, settings_.pipeline, gravity, quanta, rate_hz);
    sensor_at_last_status_[sample.node] = sample.sensor_time_ns - static_cast<std::int64_t>(1e9 / rate_hz);
    epoch_at_last_status_[sample.node] = sample.epoch;
  }
  last_sensor_ns_[sample.node] = sample.sensor_time_ns;
  last_epoch_[sample.node] = sample.epoch;
  pipeline->add(sample);
}

void HostDaemon::push(const protocol::CanFrame& frame, std::int64_t receive_time_ns) {
  ++frames_;
  if (frames_log_) {
    std::string line = settings_.frame_log_line(frame, receive_time_ns);
    line += '\n';
    frames_log_->append(line);
  }
  receiver_.push(frame, receive_time_ns);
}

std::uint16_t HostDaemon::nodes_waiting_for_info() const {
  std::uint16_t mask = 0;
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    if (receiver_.decoder().samples_without_scale(node) > 0 && receiver_.decoder().info(node) == nullptr) {
      mask = static_cast<std::uint16_t>(mask | (1U << node));
    }
  }
  return mask;
}

void HostDaemon::take_fits(bool wait) {
  if (auto results = fits_.take(wait)) {
    for (NodeFits& result : *results) {
      if (pipelines_[result.node]) pipelines_[result.node]->noise().set_fits(std::move(result.fits));
    }
  }
}

void HostDaemon::refit(bool synchronous) {
  if (fits_.busy()) {
    if (!synchronous) return;  // the previous fit is still running
    take_fits(true);
  }
  std::vector<NoiseSnapshot> snapshots;
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    NodePipeline* p = pipelines_[node].get();
    if (p == nullptr || p->samples() < settings_.min_fit_samples) continue;
    const protocol::DeviceInfo* info = receiver_.decoder().info(node);
    const double rate_hz = info != nullptr && info->output_rate_hz > 0 ? info->output_rate_hz : 200.0;
    snapshots.push_back(p->noise().snapshot(node, 1.0 / rate_hz));
  }
  if (fits_.start(std::move(snapshots)) && synchronous) take_fits(true);
}

NodeStatus HostDaemon::node_status(std::uint8_t node, double interval_s) const {
  NodeStatus n;
  n.node = node;
  const NodePipeline& p = *pipelines_[node];
  const BusDecoder& decoder = receiver_.decoder();
  const auto& classic = decoder.guard(node, protocol::FrameFormat::Classic);
  const auto& fd = decoder.guard(node, protocol::FrameFormat::Fd);
  const auto& c = classic.counters();
  const auto& f = fd.counters();
  auto frames = [&](protocol::FrameVerdict v) { return c.frames_with(v) + f.frames_with(v); };
  n.samples = p.samples();
  n.samples_last_interval = p.samples() - samples_at_last_status_[node];
  n.interval_s = interval_s;
  if (last_epoch_[node] == epoch_at_last_status_[node] && last_sensor_ns_[node] > sensor_at_last_status_[node]) {
    n.sensor_interval_s = static_cast<double>(last_sensor_ns_[node] - sensor_at_last_status_[node]) * 1e-9;
  }
  n.lost = c.samples_lost + f.samples_lost;
  n.incomplete = c.samples_incomplete + f.samples_incomplete;
  n.startup_partial = c.startup_partial + f.startup_partial;
  n.corrupted = frames(protocol::FrameVerdict::Corrupted);
  n.misrouted = frames(protocol::FrameVerdict::Misrouted);
  n.bad_length = frames(protocol::FrameVerdict::BadLength);
  n.bad_layout = frames(protocol::FrameVerdict::BadLayout);
  n.duplicate = frames(protocol::FrameVerdict::Duplicate);
  n.stale = frames(protocol::FrameVerdict::Stale);
  n.reordered = frames(protocol::FrameVerdict::Reordered);
  n.implausible = frames(protocol::FrameVerdict::Implausible);
  n.unverified = frames(protocol::FrameVerdict::Unverified);
  n.restarts = c.restarts + f.restarts;
  n.resyncs = c.resyncs + f.resyncs;
  n.info_changes = c.info_changes + f.info_changes;
  const auto& active = f.total_frames() >= c.total_frames() ? fd : classic;
  n.epoch = active.epoch();
  n.stream_state = stream::guard_state_name(active.state());
  n.samples_without_scale = decoder.samples_without_scale(node);
  n.samples_held = receiver_.samples_held(node);
  const clock::ClockEstimate clock = receiver_.clock_estimate(node);
  n.clock_valid = clock.valid;
  n.drift_ppm = clock.drift_ppm;
  n.drift_half_width_ppm = clock.drift_half_width_ppm;
  n.burst_samples = clock.burst_samples;
  n.receive_steps = clock.receive_steps;
  n.receive_step_total_ns = clock.receive_step_total_ns;
  n.latency_above_minimum_p50_us = static_cast<double>(p.latency().quantile_ns(0.5)) / 1e3;
  n.latency_above_minimum_p99_us = static_cast<double>(p.latency().quantile_ns(0.99)) / 1e3;
  const SignalCheckCounts& checks = p.checks().counts();
  n.repeats = checks.repeats;
  n.spikes = checks.spikes;
  n.late_episodes = checks.late_episodes;
  n.late_samples = checks.late_samples;
  n.integrating = p.state() != nullptr;
  n.gravity_m_s2 = p.gravity().m_s2;
  n.gravity_source = p.gravity().source;
  const MotionCounts motion = p.noise().motion();
  n.moving = motion.moving_now;
  n.still_s = motion.still_s;
  n.moving_s = motion.moving_s;
  n.noise_gaps = motion.gaps;
  n.noise_reference = motion.reference;
  n.outside_reference = motion.outside_reference;
  for (std::size_t channel = 0; channel < kChannels; ++channel) n.noise[channel] = p.noise().channel_noise(channel);
  // Noise is known after the first fit, or once the differences identify a white noise.
  n.noise_fitted =
      p.noise().fitted() || std::any_of(n.noise.begin(), n.noise.end(), [](const ChannelNoise& noise) { return noise.white.identified; });
  return n;
}

HostStatus HostDaemon::status(std::int64_t realtime_ns, const LinkStatus& link) const {
  HostStatus s;
  s.time_ns = realtime_ns;
  s.frames = frames_;
  s.link = link;
  const double interval_s = last_status_ns_ > 0 ? static_cast<double>(realtime_ns - last_status_ns_) * 1e-9 : 0.0;
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    if (pipelines_[node]) s.nodes.push_back(node_status(node, interval_s));
  }
  return s;
}

void HostDaemon::publish(std::int64_t realtime_ns, const LinkStatus& link, bool final) {
  HostStatus s = status(realtime_ns, link);
  s.final = final;
  alarm_set_.evaluate(s);
  for (StatusSink* sink : sinks_) sink->publish(s);
  for (const NodeStatus& n : s.nodes) {
    samples_at_last_status_[n.node] = n.samples;
    sensor_at_last_status_[n.node] = last_sensor_ns_[n.node];
    epoch_at_last_status_[n.node] = last_epoch_[n.node];
  }
  last_status_ns_ = realtime_ns;
}

void HostDaemon::tick(std::int64_t monotonic_ns, std::int64_t realtime_ns, const LinkStatus& link) {
  if (!started_) {
    started_ = true;
    next_status_ns_ = monotonic_ns + settings_.status_interval_ns;
    next_refit_ns_ = monotonic_ns + settings_.refit_interval_ns;
    last_status_ns_ = realtime_ns;
  }
  if (frames_log_) frames_log_->sync(monotonic_ns, false);
  for (auto& p : pipelines_) {
    if (p) p->sync(monotonic_ns, false);
  }
  // The bag's open chunk is written at the logs' cadence: a crash loses at most that much.
  if (settings_.pipeline.bag && monotonic_ns - last_bag_flush_ns_ >= settings_.pipeline.sync_interval_ns) {
    settings_.pipeline.bag->flush();
    last_bag_flush_ns_ = monotonic_ns;
  }
  take_fits(false);
  if (monotonic_ns >= next_status_ns_) {
    while (next_status_ns_ <= monotonic_ns) next_status_ns_ += settings_.status_interval_ns;
    publish(realtime_ns, link, false);
  }
  if (monotonic_ns >= next_refit_ns_) {
    while (next_refit_ns_ <= monotonic_ns) next_refit_ns_ += settings_.refit_interval_ns;
    refit(false);
  }
}

void HostDaemon::finish(std::int64_t monotonic_ns, std::int64_t realtime_ns, const LinkStatus& link) {
  receiver_.finish();
  refit(true);
  publish(realtime_ns, link, true);
  if (frames_log_) frames_log_->close();
  for (auto& p : pipelines_) {
    if (p) {
      p->sync(monotonic_ns, true);
      p->close();
    }
  }
  if (settings_.pipeline.bag) settings_.pipeline.bag->close();
}

}  // namespace vimu::host::daemon
