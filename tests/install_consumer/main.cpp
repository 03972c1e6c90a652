// A VIO stack's use of vimu after find_package(vimu), linking the receiver library only: frames
// from a link go into vimu::host::Receiver, verified samples come out with sensor, receive and
// host times and SI values. Here the frames are encoded locally (consumer_frames.hpp) and the
// program checks what comes out.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>

#include "consumer_frames.hpp"
#include "vimu/host/receiver.hpp"

int main() {
  vimu::host::Receiver::Options options;
  options.bus.fallback_info = consumer::scales();
  double gyro_x = 0.0;
  std::int64_t last_sensor_ns = -1, last_host_ns = -1;
  int samples = 0;
  vimu::host::Receiver receiver(options, [&](const vimu::host::ImuSample& s) {
    gyro_x = s.gyro_rad_s.x();
    last_sensor_ns = s.sensor_time_ns;
    last_host_ns = s.host_time_ns;
    ++samples;
  });
  consumer::send_samples(0, 10, [&](const auto& frame, std::int64_t t) { receiver.push(frame, t); });
  receiver.finish();

  const double expected = 1000.0 * 3.14159265358979323846 / 180.0;
  const bool dbc_present = std::ifstream(VIMU_DBC).good();
  std::printf("receiver: samples %d, gyro x %.6f rad/s (expected %.6f), sensor %lld ns -> host %lld ns; dbc %s\n", samples, gyro_x,
              expected, static_cast<long long>(last_sensor_ns), static_cast<long long>(last_host_ns), dbc_present ? "found" : "missing");
  const bool times_ok = last_sensor_ns == 45'000'000 && last_host_ns == 1'700'000'000'000'000'000LL + 45'000'000 + 200'000;
  return samples == 10 && std::fabs(gyro_x - expected) < 1e-9 && times_ok && dbc_present ? 0 : 1;
}
