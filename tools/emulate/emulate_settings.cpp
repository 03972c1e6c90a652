#include "emulate_settings.hpp"

#include <charconv>
#include <set>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace vimu::tools {

std::vector<double> parse_line_spec(const std::string& option, const std::string& text, std::size_t max_fields) {
  std::vector<double> fields;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t colon = text.find(':', start);
    const std::string field = text.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    double value = 0;
    const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (field.empty() || error != std::errc() || end != field.data() + field.size() || value < 0) {
      throw std::invalid_argument(option + " '" + text + "': '" + field + "' is not a non-negative number");
    }
    fields.push_back(value);
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (fields.size() > max_fields) throw std::invalid_argument(option + " '" + text + "': too many fields");
  return fields;
}

EmulateSettings load_emulate_settings(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& error) {
    throw std::runtime_error(path + ": not valid YAML: " + error.what());
  }
  if (!root.IsMap()) throw std::runtime_error(path + ": expected a map of settings");
  EmulateSettings s;
  static const std::set<std::string> kKeys = {"link", "profile", "profile_file", "rate", "node", "seed", "motion", "duration", "count", "truth",
                                              "realtime", "fast", "inject", "priority", "mlock", "bitrate", "data_bitrate",
                                              "log_interface", "wait_reader", "spin_us", "report_json", "fail_on_drop",
                                              "clock_drift_ppm", "gpio_chip", "data_ready", "camera_trigger", "sync_in", "sync_log"};
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    if (kKeys.count(key) == 0) throw std::runtime_error(path + ": unknown key '" + key + "'");
    const YAML::Node& value = item.second;
    try {
      if (key == "link") s.link = value.as<std::string>();
      if (key == "profile") s.profile = value.as<std::string>();
      if (key == "profile_file") s.profile_file = value.as<std::string>();
      if (key == "rate") s.rate_hz = value.as<std::uint32_t>();
      if (key == "node") {
        const int node = value.as<int>();
        if (node < 0 || node > 15) throw std::runtime_error(path + ": node must be 0-15");
        s.node = static_cast<std::uint8_t>(node);
      }
      if (key == "seed") s.seed = value.as<std::uint64_t>();
      if (key == "clock_drift_ppm") s.clock_drift_ppm = value.as<double>();
      if (key == "motion") s.motion = value.as<std::string>();
      if (key == "duration") s.duration_s = value.as<double>();
      if (key == "count") s.count = value.as<std::uint64_t>();
      if (key == "truth") s.truth = value.as<std::string>();
      if (key == "realtime") s.realtime = value.as<bool>();
      if (key == "fast") s.realtime = !value.as<bool>();
      if (key == "inject") {
        if (value.IsScalar()) {
          s.inject.push_back(value.as<std::string>());
        } else {
          for (const auto& fault : value) s.inject.push_back(fault.as<std::string>());
        }
      }
      if (key == "priority") s.priority = value.as<int>();
      if (key == "mlock") s.lock_memory = value.as<bool>();
      if (key == "bitrate") s.bitrate = value.as<std::uint32_t>();
      if (key == "data_bitrate") s.data_bitrate = value.as<std::uint32_t>();
      if (key == "log_interface") s.log_interface = value.as<std::string>();
      if (key == "wait_reader") s.wait_reader_s = value.as<double>();
      if (key == "spin_us") s.spin_us = value.as<double>();
      if (key == "gpio_chip") s.gpio_chip = value.as<std::string>();
      if (key == "data_ready") s.data_ready = value.as<std::string>();
      if (key == "camera_trigger") s.camera_trigger = value.as<std::string>();
      if (key == "sync_in") s.sync_in = value.as<std::string>();
      if (key == "sync_log") s.sync_log = value.as<std::string>();
      if (key == "report_json") s.report_json = value.as<std::string>();
      if (key == "fail_on_drop") s.fail_on_drop = value.as<bool>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(path + ": line " + std::to_string(value.Mark().line + 1) + ": bad value for '" + key + "'");
    }
  }
  if (root["profile"] && root["profile_file"]) throw std::runtime_error(path + ": give profile or profile_file, not both");
  return s;
}

void apply_given_options(const CLI::App& command, const EmulateSettings& given, EmulateSettings& s) {
  auto given_option = [&](const char* name) { return command.get_option(name)->count() > 0; };
  if (given_option("--link")) s.link = given.link;
  if (given_option("--profile")) {
    s.profile = given.profile;
    s.profile_file.clear();
  }
  if (given_option("--profile-file")) s.profile_file = given.profile_file;
  if (given_option("--rate")) s.rate_hz = given.rate_hz;
  if (given_option("--node")) s.node = given.node;
  if (given_option("--seed")) s.seed = given.seed;
  if (given_option("--clock-drift-ppm")) s.clock_drift_ppm = given.clock_drift_ppm;
  if (given_option("--motion")) s.motion = given.motion;
  if (given_option("--duration")) s.duration_s = given.duration_s;
  if (given_option("--count")) s.count = given.count;
  if (given_option("--truth")) s.truth = given.truth;
  if (given_option("--realtime")) s.realtime = given.realtime;
  if (given_option("--inject")) s.inject = given.inject;
  if (given_option("--priority")) s.priority = given.priority;
  if (given_option("--mlock")) s.lock_memory = given.lock_memory;
  if (given_option("--bitrate")) s.bitrate = given.bitrate;
  if (given_option("--data-bitrate")) s.data_bitrate = given.data_bitrate;
  if (given_option("--log-interface")) s.log_interface = given.log_interface;
  if (given_option("--wait-reader")) s.wait_reader_s = given.wait_reader_s;
  if (given_option("--spin-us")) s.spin_us = given.spin_us;
  if (given_option("--gpio-chip")) s.gpio_chip = given.gpio_chip;
  if (given_option("--data-ready")) s.data_ready = given.data_ready;
  if (given_option("--camera-trigger")) s.camera_trigger = given.camera_trigger;
  if (given_option("--sync-in")) s.sync_in = given.sync_in;
  if (given_option("--sync-log")) s.sync_log = given.sync_log;
  if (given_option("--report-json")) s.report_json = given.report_json;
  if (given_option("--fail-on-drop")) s.fail_on_drop = given.fail_on_drop;
}

}  // namespace vimu::tools
