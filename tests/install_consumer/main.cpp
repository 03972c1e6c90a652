// A VIO stack's use of vimu after find_package(vimu): frames from a link go into
// vimu::host::Receiver, verified samples come out with sensor, receive and host times and SI
// values; or the whole daemon pipeline (vimu::host::daemon::HostDaemon) runs in-process and
// reports every node to a status sink. Here the frames are encoded locally (half of full
// scale on gyro x, 200 Hz, nodes 0 and 5) and the example checks what comes out.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>

#include "vimu/host/daemon/host_daemon.hpp"
#include "vimu/host/receiver.hpp"
#include "vimu/protocol/classic.hpp"

namespace {

vimu::protocol::DeviceInfo scales() {  // until the sensor's INFO frame arrives
  vimu::protocol::DeviceInfo info;
  info.output_rate_hz = 200;
  info.gyro_full_scale_dps = 2000;
  info.accel_full_scale_g = 8;
  return info;
}

template <typename Push>
void send_samples(std::uint8_t node, std::uint32_t count, Push push) {
  for (std::uint32_t k = 0; k < count; ++k) {
    vimu::protocol::SampleRecord sample;
    sample.counter = k;
    sample.sensor_time_ns = 5'000'000ULL * k;
    sample.gyro_fs_q31[0] = 1 << 30;  // half of full scale
    vimu::protocol::classic::SampleFrames frames;
    vimu::protocol::classic::encode_sample(sample, vimu::protocol::kDefaultBusBaseId, node, frames);
    for (const auto& frame : frames) push(frame, 1'700'000'000'000'000'000LL + 5'000'000LL * k + 200'000);  // 0.2 ms later
  }
}

struct CountingSink final : vimu::host::daemon::StatusSink {
  std::size_t nodes = 0;
  std::uint64_t samples = 0;
  void publish(const vimu::host::daemon::HostStatus& status) override {
    nodes = status.nodes.size();
    samples = 0;
    for (const auto& n : status.nodes) samples += n.samples;
  }
};

}  // namespace

int main() {
  vimu::host::Receiver::Options options;
  options.bus.fallback_info = scales();
  double gyro_x = 0.0;
  std::int64_t last_sensor_ns = -1, last_host_ns = -1;
  int samples = 0;
  vimu::host::Receiver receiver(options, [&](const vimu::host::ImuSample& s) {
    gyro_x = s.gyro_rad_s.x();
    last_sensor_ns = s.sensor_time_ns;
    last_host_ns = s.host_time_ns;
    ++samples;
  });
  send_samples(0, 10, [&](const auto& frame, std::int64_t t) { receiver.push(frame, t); });
  receiver.finish();

  vimu::host::daemon::DaemonSettings settings;  // no log_dir: no files
  settings.receiver.bus.fallback_info = scales();
  vimu::host::daemon::HostDaemon daemon(settings);
  CountingSink sink;
  daemon.add_sink(&sink);
  for (std::uint8_t node : {0, 5}) send_samples(node, 400, [&](const auto& frame, std::int64_t t) { daemon.push(frame, t); });
  daemon.finish(0, 0, {});

  const double expected = 1000.0 * 3.14159265358979323846 / 180.0;
  const bool dbc_present = std::ifstream(VIMU_DBC).good();
  std::printf(
      "receiver: samples %d, gyro x %.6f rad/s (expected %.6f), sensor %lld ns -> host %lld ns; daemon: %zu nodes, "
      "%llu samples; dbc %s\n",
      samples, gyro_x, expected, static_cast<long long>(last_sensor_ns), static_cast<long long>(last_host_ns), sink.nodes,
      static_cast<unsigned long long>(sink.samples), dbc_present ? "found" : "missing");
  const bool times_ok = last_sensor_ns == 45'000'000 && last_host_ns == 1'700'000'000'000'000'000LL + 45'000'000 + 200'000;
  const bool daemon_ok = sink.nodes == 2 && sink.samples == 800;
  return samples == 10 && std::fabs(gyro_x - expected) < 1e-9 && times_ok && daemon_ok && dbc_present ? 0 : 1;
}
