// Runs N steps of the everything-on emulator (static, classic CAN) and prints a digest of
// every frame byte: for callgrind instruction counts per sample (tools/bench-firmware.sh)
// and for comparing output across compilers and optimization levels (tests/CMakeLists.txt).
// Usage: count_firmware_steps [N] [static|course]
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware_config.hpp"

int main(int argc, char** argv) {
  const unsigned long steps = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 100000;
  const bool course = argc > 2 && std::strcmp(argv[2], "course") == 0;
  vimu::firmware::ImuEmulator imu;
  if (imu.configure(vimu::bench::everything_on(course ? vimu::firmware::MotionKind::Course : vimu::firmware::MotionKind::Static,
                                               vimu::firmware::Encoding::Classic)) != vimu::firmware::ConfigError::None) {
    std::fprintf(stderr, "configuration refused\n");
    return 1;
  }
  vimu::firmware::StepOutput out;
  unsigned long long digest = 1469598103934665603ULL;  // FNV-1a 64 over all frame bytes
  for (unsigned long i = 0; i < steps; ++i) {
    imu.step(out);
    for (std::size_t f = 0; f < out.frame_count; ++f) {
      for (std::size_t b = 0; b < out.frames[f].length; ++b) {
        digest = (digest ^ out.frames[f].data[b]) * 1099511628211ULL;
      }
    }
  }
  std::printf("%lu steps, frame digest %016llx\n", steps, digest);
  return 0;
}
