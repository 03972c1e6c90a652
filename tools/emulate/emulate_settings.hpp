#pragma once
// Settings of `vimu emulate`: from the command line, or a YAML file with the same keys
// (long option names with '_' for '-'; `inject` is a list); given flags override the file.
// Both through one option table (emulate_option_table), so both get the same checks.
#include <cstdint>
#include <string>
#include <vector>

#include "options/cli.hpp"

#include "options/option_table.hpp"
#include "vimu/firmware/errors/error_model.hpp"
#include "vimu/drivers/link_spec.hpp"
#include "vimu/firmware/profiles.hpp"

namespace vimu::tools {

struct EmulateSettings {
  std::string link = "candump:-";
  std::string profile{firmware::kDefaultProfileName};
  std::string profile_file;   // a device profile YAML instead of a built-in profile
  std::uint32_t rate_hz = 0;  // 0: the profile's
  std::uint8_t node = 0;
  std::uint64_t seed = 1;
  double clock_drift_ppm = 0;  // the sensor clock runs fast by this much
  std::string motion = "static";
  double duration_s = 10;
  std::uint64_t count = 0;  // samples; 0: from duration_s
  std::string truth;
  bool realtime = true;
  std::vector<std::string> inject;
  int priority = 0;
  bool lock_memory = false;
  std::uint32_t bitrate = 1000000;
  std::uint32_t data_bitrate = 5000000;
  std::string log_interface = "vcan0";
  double wait_reader_s = 30;
  // GPIO (libgpiod): a chip and line offsets; empty = not used.
  std::string gpio_chip;
  std::string data_ready;      // OFFSET[:WIDTH_US], default width 8 us
  std::string camera_trigger;  // OFFSET:DIVIDER[:WIDTH_US], default width 100 us
  std::string sync_in;         // OFFSET
  std::string sync_log;        // CSV of sync-in edges and the samples that carry them
  double spin_us = 200;        // real time: poll the clock for the last 200 us before a tick
  std::string report_json;
  bool fail_on_drop = false;
  // Not a command-line option: set by callers such as `vimu synth --noise-off`.
  std::uint32_t enabled_terms = firmware::kAllErrorTerms;
};

// "OFFSET[:A[:B]]" -> numbers; throws std::invalid_argument naming the option.
std::vector<double> parse_line_spec(const std::string& option, const std::string& text, std::size_t max_fields);

// Runs the emulator with these settings (what `vimu emulate` does after parsing).
int run_emulate(EmulateSettings settings);

// Every option of `vimu emulate`: the command line and the --config YAML read through it.
OptionTable<EmulateSettings> emulate_option_table();
// Throws std::runtime_error naming the file, the line, the key and the problem.
EmulateSettings load_emulate_settings(const OptionTable<EmulateSettings>& table, const std::string& path);

}  // namespace vimu::tools
