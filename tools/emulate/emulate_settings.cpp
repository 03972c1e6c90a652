#include "emulate_settings.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "options/interface_name.hpp"

namespace vimu::tools {
namespace {

std::string profile_names() {
  std::string names;
  for (const auto& profile : firmware::kProfiles) {
    if (!names.empty()) names += ", ";
    names += std::string(profile.name);
  }
  return names;
}

std::string profile_problem(const std::string& name) {
  return firmware::find_profile(name) == nullptr ? "unknown profile '" + name + "' (" + profile_names() + ")" : std::string();
}

std::string existing_file_problem(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return "'" + path + "' is not an existing regular file";
  return {};
}

}  // namespace

std::vector<double> parse_line_spec(const std::string& option, const std::string& text, std::size_t max_fields) {
  std::vector<double> fields;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t colon = text.find(':', start);
    const std::string field = text.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    double value = 0;  // the options' number parser: NaN and infinities are refused too
    if (!number_problem(field, NumberRange<double>{0.0, 1e9}, value).empty()) {
      throw std::invalid_argument(option + " '" + text + "': '" + field + "' is not a non-negative number");
    }
    fields.push_back(value);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (fields.size() > max_fields) throw std::invalid_argument(option + " '" + text + "': too many fields");
  return fields;
}

OptionTable<EmulateSettings> emulate_option_table() {
  using S = EmulateSettings;
  OptionTable<S> table;
  table
      .text("link", &S::link,
            "can:IFACE | canfd:IFACE | serial:DEV[@BAUD] | pty[:LINK] (LINK: a symbolic link naming the pty while it runs) | candump:FILE "
            "| candump-fd:FILE (- = stdout)")
      .text("profile", &S::profile, "device profile (" + profile_names() + ")", profile_problem)
      .text("profile-file", &S::profile_file,
            "a device profile YAML (e.g. from vimu allan --profile-out): rate, ranges and the full error model", existing_file_problem)
      .number("rate", &S::rate_hz, {0U, 10000U}, "sample rate in Hz (0: the profile's)")
      .number("node", &S::node, {std::uint8_t{0}, std::uint8_t{15}}, "node id")
      .number("seed", &S::seed, {std::uint64_t{0}, std::numeric_limits<std::uint64_t>::max()},
              "random seed (same seed and settings: same frames)")
      .number("clock-drift-ppm", &S::clock_drift_ppm, {-1000.0, 1000.0}, "the sensor clock runs fast by this many ppm (sensor time stamps)")
      .text("motion", &S::motion, "static | course | feed:FILE (EuRoC imu0 CSV of ideal rates and forces)")
      .number("duration", &S::duration_s, {0.001, kMaxDuration_s}, "seconds to emulate")
      .number("count", &S::count, {std::uint64_t{0}, kMaxSamples}, "samples to emulate (overrides --duration; 0: from it)")
      .text("truth", &S::truth, "write the noise-free ground truth as an EuRoC state CSV")
      .flag("realtime", "--realtime,!--fast", &S::realtime, "real time (default) or as fast as the link takes")
      .list("inject", &S::inject,
            "fault: drop|corrupt|duplicate|reorder|delay|stuck|outlier|frozen with rate=P, every=N or at=K1;K2 "
            "(and axis=, length=, size=, ms=, bits=, frames=); repeatable")
      .number("priority", &S::priority, {0, 99}, "SCHED_FIFO priority when permitted (0: normal scheduling)")
      .flag("mlock", "--mlock", &S::lock_memory, "lock memory (mlockall) when permitted")
      .number("bitrate", &S::bitrate, {5000U, 1000000U}, "CAN (nominal) bit rate, for the load check")
      .number("data-bitrate", &S::data_bitrate, {5000U, 15000000U}, "CAN FD data bit rate, for the load check")
      .text("log-interface", &S::log_interface, "interface name written in candump logs", interface_name_problem)
      .number("wait-reader", &S::wait_reader_s, {0.0, 86400.0}, "pty: wait this many seconds for a reader to open it (0: don't)")
      .text("gpio-chip", &S::gpio_chip, "GPIO chip for the sync lines (e.g. gpiochip0)")
      .text("data-ready", &S::data_ready, "data-ready output: LINE[:WIDTH_US] (default 8 us), a pulse per sample")
      .text("camera-trigger", &S::camera_trigger,
            "camera-trigger output: LINE:DIVIDER[:WIDTH_US] (default 100 us), a pulse every DIVIDER samples")
      .text("sync-in", &S::sync_in, "sync-in input LINE: rising edges flag the nearest sample (status bit)")
      .text("sync-log", &S::sync_log, "write each sync-in edge and the sample that carries it (CSV)")
      .number("spin-us", &S::spin_us, {0.0, 5000.0},
              "real time: sleep until this many us before each tick, then poll the clock (0: sleep only)")
      .text("report-json", &S::report_json, "write counts, lateness and injected faults as JSON here")
      .flag("fail-on-drop", "--fail-on-drop", &S::fail_on_drop, "exit 1 if any frame was dropped")
      .yaml_alias("fast", [](const YAML::Node& node, S& s) { s.realtime = !OptionTable<S>::boolean(node); });
  return table;
}

EmulateSettings load_emulate_settings(const OptionTable<EmulateSettings>& table, const std::string& path) {
  EmulateSettings settings;
  const std::vector<std::string> keys = table.load_yaml(path, settings);
  const auto has = [&keys](const char* key) { return std::find(keys.begin(), keys.end(), key) != keys.end(); };
  if (has("profile") && has("profile_file")) throw std::runtime_error(path + ": give profile or profile_file, not both");
  return settings;
}

}  // namespace vimu::tools
