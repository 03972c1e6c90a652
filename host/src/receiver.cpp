#include "vimu/host/receiver.hpp"

#include <algorithm>
#include <limits>

namespace vimu::host {

Receiver::Receiver(Options options, Callback on_sample)
    : on_sample_(std::move(on_sample)),
      decoder_(options.bus, [this](const DecodedSample& sample) { deliver(sample); }) {
  clocks_.fill(clock::ClockAligner(options.clock_window_ns));
  last_host_time_ns_.fill(kNoTime);
  last_sensor_time_ns_.fill(kNoTime);
}

protocol::FrameVerdict Receiver::push(const protocol::CanFrame& frame, std::int64_t receive_time_ns) {
  receive_time_ns_ = receive_time_ns;
  return decoder_.push(frame);
}

void Receiver::finish() { decoder_.finish(); }

void Receiver::deliver(const DecodedSample& decoded) {
  ImuSample s;
  s.node = decoded.node;
  s.resolution = decoded.resolution;
  s.counter = decoded.raw.counter;
  s.sensor_time_ns = decoded.resolution == WireResolution::Classic16
                         ? unwrappers_[decoded.node].unwrap_ns(static_cast<std::uint32_t>(decoded.raw.sensor_time_ns / 1000U))
                         : static_cast<std::int64_t>(decoded.raw.sensor_time_ns);
  s.receive_time_ns = receive_time_ns_;
  clock::ClockAligner& aligner = clocks_[decoded.node];
  aligner.add(s.sensor_time_ns, s.receive_time_ns);
  // The estimate moves as the lower envelope is learned (at the start, a burst of samples
  // read at once shares one receive time); host times advance by at least half the sensor
  // step so that logs keep increasing, nearly uniform timestamps (EuRoC readers need them).
  std::int64_t& last = last_host_time_ns_[decoded.node];
  std::int64_t& last_sensor = last_sensor_time_ns_[decoded.node];
  const std::int64_t minimum_step = last_sensor == kNoTime ? 1 : std::max<std::int64_t>(1, (s.sensor_time_ns - last_sensor) / 2);
  s.host_time_ns = last == kNoTime ? aligner.host_time_ns(s.sensor_time_ns)
                                   : std::max(aligner.host_time_ns(s.sensor_time_ns), last + minimum_step);
  last = s.host_time_ns;
  last_sensor = s.sensor_time_ns;
  s.gyro_rad_s = decoded.si.gyro_rad_s;
  s.accel_m_s2 = decoded.si.accel_m_s2;
  s.temperature_degc = decoded.si.temperature_degc;
  s.status = decoded.si.status;
  ++delivered_;
  if (on_sample_) on_sample_(s);
}

}  // namespace vimu::host
