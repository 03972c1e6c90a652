// The firmware core on the PC with no OS timing: the board settings from the command line,
// the serial byte stream (what the Cortex-M image sends on its UART) to stdout, as fast as
// it can. Built twice by the tests: with the compiler's __int128 and with the portable one
// that a 32-bit core uses, so the two arithmetic paths are compared byte for byte on x86.
//
// Usage: vimu_native_sim [key=value ...]   (keys: boards/common/include/vimu/boards/board_settings.hpp)
#include <cstdio>
#include <string>

#include "vimu/boards/board_settings.hpp"
#include "vimu/firmware/imu_emulator.hpp"

int main(int argc, char** argv) {
  std::string text;
  for (int i = 1; i < argc; ++i) (text += argv[i]) += ' ';
  vimu::boards::BoardSettings settings;
  const vimu::boards::SettingsResult parsed = vimu::boards::parse_board_settings(text, settings);
  if (parsed.error != vimu::boards::SettingsError::None) {
    std::fprintf(stderr, "vimu_native_sim: '%.*s': %s\n", static_cast<int>(parsed.item.size()), parsed.item.data(),
                 vimu::boards::describe(parsed.error));
    return 2;
  }
  if (settings.count == 0) {
    std::fprintf(stderr, "vimu_native_sim: give count=N (samples)\n");
    return 2;
  }
  static vimu::firmware::ImuEmulator imu;
  static vimu::firmware::StepOutput out;
  if (imu.configure(vimu::boards::imu_config(settings)) != vimu::firmware::ConfigError::None) {
    std::fprintf(stderr, "vimu_native_sim: bad configuration: %s\n", imu.error_detail());
    return 2;
  }
  for (std::uint64_t k = 0; k < settings.count; ++k) {
    if (imu.step(out) != vimu::firmware::StepResult::Ok) break;
    if (std::fwrite(out.serial_bytes.data(), 1, out.serial_size, stdout) != out.serial_size) {
      std::perror("vimu_native_sim: stdout");
      return 1;
    }
  }
  return std::fflush(stdout) == 0 ? 0 : 1;
}
