#pragma once
// What a board runs: a few key=value settings, as text. A real part would keep them in a
// provisioning sector of its flash; the Cortex-M image reads them from one (qemu loads the
// text there, tools/mcu.sh), the PC boards from their command line. The same text gives the
// same ImuConfig on every board, so the same bytes.
//
//   profile=course motion=course seed=11 count=20000 node=0 paced=0 errors=profile
//
// Keys (one table, kSettingKeys in board_settings.cpp): profile (a built-in profile's name),
// motion (static | course), seed, count (samples; 0 = until reset), node (0-15), paced (1: one
// sample per tick of the board's timer, real time; 0: as fast as the link takes), errors
// (profile: the profile's terms; all: every error term on, as the firmware benchmarks run it,
// add_every_error_term below). Unknown keys, bad values and
// duplicates are refused: a board that silently ran a default would be a wrong test rig.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vimu/firmware/imu_emulator.hpp"

namespace vimu::boards {

struct BoardSettings {
  std::uint8_t profile_id = 1;  // firmware::kProfiles id ("course")
  firmware::MotionKind motion = firmware::MotionKind::Static;
  std::uint64_t seed = 1;
  std::uint64_t count = 0;
  std::uint8_t node = 0;
  bool paced = false;
  bool every_error_term = false;
};

// Longest settings text a board accepts (the Cortex-M image's provisioning sector is 1 KiB).
inline constexpr std::size_t kMaxSettingsText = 512;

enum class SettingsError : std::uint8_t { None, TooLong, NotKeyValue, UnknownKey, BadValue, Duplicate };
struct SettingsResult {
  SettingsError error = SettingsError::None;
  std::string_view item;  // the offending key=value item, for the message
};
const char* describe(SettingsError error);

// Parses `text` (ends at its size, a NUL or an erased-flash 0xFF byte) into `out`, which keeps
// its defaults for keys not given.
// Never inlined: its locals would sit on the caller's frame under the sample loop (a
// microcontroller's stack bound is the sum along the deepest path; link-time optimization
// inlines across files).
[[gnu::noinline]] SettingsResult parse_board_settings(std::string_view text, BoardSettings& out);

// The emulator configuration these settings stand for: the profile's, with the seed, motion
// and node, the serial encoding (CAN FD frames in COBS packets, as `vimu emulate` sends on a
// serial link).
firmware::ImuConfig imu_config(const BoardSettings& settings);

// The benchmark configuration: on top of the profile's noise, one Gauss-Markov term, turn-on
// bias, temperature coefficient, scale factor, misalignment, g-sensitivity, a warm-up and 50 ppm
// clock drift, every term enabled (tools/bench-firmware.sh on x86, tools/bench-mcu.sh on qemu).
void add_every_error_term(firmware::ImuConfig& config);

}  // namespace vimu::boards
