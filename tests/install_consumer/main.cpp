// A VIO stack's use of vimu after find_package(vimu): frames from a link go into
// vimu::host::Receiver, verified samples come out with sensor, receive and host times and SI
// values. Here the frames are encoded locally (half of full scale on gyro x, 200 Hz) and
// the example checks what comes out.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>

#include "vimu/host/receiver.hpp"
#include "vimu/protocol/classic.hpp"

int main() {
  vimu::protocol::DeviceInfo info;  // scales until the sensor's INFO frame arrives
  info.output_rate_hz = 200;
  info.gyro_full_scale_dps = 2000;
  info.accel_full_scale_g = 8;
  vimu::host::Receiver::Options options;
  options.bus.fallback_info = info;
  double gyro_x = 0.0;
  std::int64_t last_sensor_ns = -1, last_host_ns = -1;
  int samples = 0;
  vimu::host::Receiver receiver(options, [&](const vimu::host::ImuSample& s) {
    gyro_x = s.gyro_rad_s.x();
    last_sensor_ns = s.sensor_time_ns;
    last_host_ns = s.host_time_ns;
    ++samples;
  });
  const std::int64_t host_start_ns = 1'700'000'000'000'000'000LL;
  for (std::uint32_t k = 0; k < 10; ++k) {
    vimu::protocol::SampleRecord sample;
    sample.counter = k;
    sample.sensor_time_ns = 5'000'000ULL * k;
    sample.gyro_fs_q31[0] = 1 << 30;  // half of full scale
    vimu::protocol::classic::SampleFrames frames;
    vimu::protocol::classic::encode_sample(sample, vimu::protocol::kDefaultBusBaseId, 0, frames);
    for (const auto& frame : frames) receiver.push(frame, host_start_ns + 5'000'000LL * k + 200'000);  // 0.2 ms later
  }
  const double expected = 1000.0 * 3.14159265358979323846 / 180.0;
  const bool dbc_present = std::ifstream(VIMU_DBC).good();
  std::printf("samples %d, gyro x %.6f rad/s (expected %.6f), sensor %lld ns -> host %lld ns, dbc %s\n", samples, gyro_x,
              expected, static_cast<long long>(last_sensor_ns), static_cast<long long>(last_host_ns),
              dbc_present ? "found" : "missing");
  const bool times_ok = last_sensor_ns == 45'000'000 && last_host_ns == host_start_ns + 45'000'000 + 200'000;
  return samples == 10 && std::fabs(gyro_x - expected) < 1e-9 && times_ok && dbc_present ? 0 : 1;
}
