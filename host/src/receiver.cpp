#include "vimu/host/receiver.hpp"

#include <algorithm>

namespace vimu::host {

Receiver::Receiver(Options options, Callback on_sample)
    : options_(std::move(options)),
      on_sample_(std::move(on_sample)),
      decoder_(options_.bus, [this](const DecodedSample& sample) { deliver(sample); }) {
  for (auto& node : nodes_) node.aligner = clock::ClockAligner(options_.clock);
}

protocol::FrameVerdict Receiver::push(const protocol::CanFrame& frame, std::int64_t receive_time_ns) {
  return decoder_.push(frame, receive_time_ns);
}

void Receiver::finish() {
  decoder_.finish();
  for (auto& node : nodes_) flush(node);
}

clock::ClockEstimate Receiver::clock_estimate(std::uint8_t node) const {
  clock::ClockEstimate e = nodes_[node].aligner.estimate();
  e.receive_steps += nodes_[node].restart_steps;
  return e;
}

void Receiver::deliver(const DecodedSample& decoded) {
  NodeClock& node = nodes_[decoded.node];
  if (node.any && decoded.epoch != node.epoch) {
    flush(node);
    node.aligner.new_epoch();
    node.epoch_start = true;
  }
  node.any = true;
  node.epoch = decoded.epoch;
  ImuSample s;
  s.node = decoded.node;
  s.resolution = decoded.resolution;
  s.counter = decoded.raw.counter;
  s.epoch = decoded.epoch;
  s.sensor_time_ns = decoded.sensor_time_ns;
  s.receive_time_ns = decoded.receive_time_ns;
  s.gyro_rad_s = decoded.si.gyro_rad_s;
  s.accel_m_s2 = decoded.si.accel_m_s2;
  s.temperature_degc = decoded.si.temperature_degc;
  s.status = decoded.si.status;
  node.aligner.add(s.sensor_time_ns, s.receive_time_ns);
  node.held.push_back(s);
  if (node.aligner.settled() || node.held.size() >= options_.max_held_samples) flush(node);
}

void Receiver::flush(NodeClock& node) {
  while (!node.held.empty()) {
    ImuSample s = node.held.front();
    node.held.pop_front();
    std::int64_t host = node.aligner.host_time_ns(s.sensor_time_ns);
    if (node.epoch_start) {
      // A new epoch: its host times come from its own receive times; if those went back
      // (a log that was spliced, a host clock set back), continue after the last one.
      node.epoch_start = false;
      node.epoch_shift_ns = 0;
      if (node.last_host_ns != INT64_MIN && host + node.epoch_shift_ns <= node.last_host_ns) {
        node.epoch_shift_ns = node.last_host_ns + 1'000'000 - host;
        ++node.restart_steps;
      }
      node.last_sensor_ns = s.sensor_time_ns;
    }
    host += node.epoch_shift_ns;
    // The estimate moves as the lower envelope is learned; host times advance by at least
    // half the sensor step so that logs keep increasing, nearly uniform timestamps.
    if (node.last_host_ns != INT64_MIN) {
      const std::int64_t minimum_step = std::max<std::int64_t>(1, (s.sensor_time_ns - node.last_sensor_ns) / 2);
      host = std::max(host, node.last_host_ns + minimum_step);
    }
    s.host_time_ns = host;
    node.last_host_ns = host;
    node.last_sensor_ns = s.sensor_time_ns;
    ++delivered_;
    if (on_sample_) on_sample_(s);
  }
}

}  // namespace vimu::host
