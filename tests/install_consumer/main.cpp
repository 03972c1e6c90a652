// Encodes one sample, decodes it through vimu::host::BusDecoder, checks the SI value.
#include <cmath>
#include <cstdio>
#include <fstream>

#include "vimu/host/bus_decoder.hpp"
#include "vimu/protocol/classic.hpp"

int main() {
  vimu::protocol::DeviceInfo info;
  info.output_rate_hz = 200;
  info.gyro_full_scale_dps = 2000;
  info.accel_full_scale_g = 8;
  vimu::host::BusDecoder::Options options;
  options.fallback_info = info;
  double gyro_x = 0.0;
  int samples = 0;
  vimu::host::BusDecoder decoder(options, [&](const vimu::host::DecodedSample& s) {
    gyro_x = s.si.gyro_rad_s.x();
    ++samples;
  });
  vimu::protocol::SampleRecord sample;
  sample.gyro_fs_q31[0] = 1 << 30;  // half of full scale
  vimu::protocol::classic::SampleFrames frames;
  vimu::protocol::classic::encode_sample(sample, vimu::protocol::kDefaultBusBaseId, 0, frames);
  for (const auto& frame : frames) decoder.push(frame);
  const double expected = 1000.0 * 3.14159265358979323846 / 180.0;
  const bool dbc_present = std::ifstream(VIMU_DBC).good();
  std::printf("samples %d, gyro x %.6f rad/s (expected %.6f), dbc %s\n", samples, gyro_x, expected,
              dbc_present ? "found" : "missing");
  return samples == 1 && std::fabs(gyro_x - expected) < 1e-9 && dbc_present ? 0 : 1;
}
