#include "vimu/boards/board_settings.hpp"

#include "vimu/firmware/profiles.hpp"

namespace vimu::boards {
namespace {

constexpr bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Decimal, no sign, no overflow.
bool parse_unsigned(std::string_view text, std::uint64_t limit, std::uint64_t& out) {
  if (text.empty() || text.size() > 20) return false;
  std::uint64_t value = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return false;
    const auto digit = static_cast<std::uint64_t>(c - '0');
    if (digit > limit || __builtin_mul_overflow(value, 10U, &value) || value > limit - digit) return false;  // (no divide call)
    value += digit;
  }
  out = value;
  return true;
}

bool set_profile(std::string_view value, BoardSettings& s) {
  const firmware::DeviceProfile* profile = firmware::find_profile(value);
  if (profile == nullptr) return false;
  s.profile_id = profile->id;
  return true;
}
bool set_motion(std::string_view value, BoardSettings& s) {
  if (value == "static")
    s.motion = firmware::MotionKind::Static;
  else if (value == "course")
    s.motion = firmware::MotionKind::Course;
  else
    return false;  // a feed needs a host: not a board setting
  return true;
}
bool set_seed(std::string_view value, BoardSettings& s) { return parse_unsigned(value, UINT64_MAX, s.seed); }
bool set_count(std::string_view value, BoardSettings& s) { return parse_unsigned(value, UINT64_MAX, s.count); }
bool set_node(std::string_view value, BoardSettings& s) {
  std::uint64_t node = 0;
  if (!parse_unsigned(value, protocol::kMaxNodes - 1U, node)) return false;
  s.node = static_cast<std::uint8_t>(node);
  return true;
}
bool set_flag(std::string_view value, bool& flag) {
  if (value != "0" && value != "1") return false;
  flag = value == "1";
  return true;
}
bool set_paced(std::string_view value, BoardSettings& s) { return set_flag(value, s.paced); }
bool set_errors(std::string_view value, BoardSettings& s) {
  if (value != "profile" && value != "all") return false;
  s.every_error_term = value == "all";
  return true;
}

struct SettingKey {
  std::string_view key;
  bool (*set)(std::string_view value, BoardSettings& settings);
};
// A new setting is one entry here (and its field in BoardSettings).
constexpr SettingKey kSettingKeys[] = {
    {"profile", set_profile}, {"motion", set_motion}, {"seed", set_seed},     {"count", set_count},
    {"node", set_node},       {"paced", set_paced},   {"errors", set_errors},
};
constexpr std::size_t kKeyCount = sizeof(kSettingKeys) / sizeof(kSettingKeys[0]);
static_assert(kKeyCount <= 32, "the duplicate check keeps one bit per key");

}  // namespace

const char* describe(SettingsError error) {
  switch (error) {
    case SettingsError::None:
      return "ok";
    case SettingsError::TooLong:
      return "the settings text is longer than 512 bytes";
    case SettingsError::NotKeyValue:
      return "an item is not key=value";
    case SettingsError::UnknownKey:
      return "unknown key (profile, motion, seed, count, node, paced, errors)";
    case SettingsError::BadValue:
      return "bad value (profile: a built-in name; motion: static|course; errors: profile|all; numbers: decimal; node 0-15; flags 0|1)";
    case SettingsError::Duplicate:
      return "a key is given twice";
  }
  return "unknown settings error";
}

SettingsResult parse_board_settings(std::string_view text, BoardSettings& out) {
  std::size_t end = 0;
  while (end < text.size() && text[end] != '\0' && text[end] != '\xff') ++end;
  text = std::string_view(text.data(), end);  // (substr could throw: no exceptions here)
  if (text.size() > kMaxSettingsText) return {SettingsError::TooLong, {}};
  BoardSettings parsed = out;
  std::uint32_t seen = 0;
  std::size_t position = 0;
  while (position < text.size()) {
    while (position < text.size() && is_space(text[position])) ++position;
    std::size_t stop = position;
    while (stop < text.size() && !is_space(text[stop])) ++stop;
    if (stop == position) break;
    const std::string_view item(text.data() + position, stop - position);
    position = stop;
    std::size_t equals = 0;  // (a loop, not find(): no memchr in a microcontroller's image)
    while (equals < item.size() && item[equals] != '=') ++equals;
    if (equals == item.size() || equals == 0) return {SettingsError::NotKeyValue, item};
    const std::string_view key(item.data(), equals), value(item.data() + equals + 1, item.size() - equals - 1);
    std::size_t index = 0;
    while (index < kKeyCount && kSettingKeys[index].key != key) ++index;
    if (index == kKeyCount) return {SettingsError::UnknownKey, item};
    if (((seen >> index) & 1U) != 0) return {SettingsError::Duplicate, item};
    seen |= 1U << index;
    if (!kSettingKeys[index].set(value, parsed)) return {SettingsError::BadValue, item};
  }
  out = parsed;
  return {};
}

firmware::ImuConfig imu_config(const BoardSettings& settings) {
  const firmware::DeviceProfile* profile = firmware::find_profile(settings.profile_id);
  firmware::ImuConfig config = firmware::config_from_profile(profile != nullptr ? *profile : firmware::default_profile());
  config.seed = settings.seed;
  config.motion = settings.motion;
  config.node = settings.node;
  config.encoding = firmware::Encoding::Serial;
  config.truth_pose = false;  // these boards send the serial stream only, which carries no pose
  if (settings.every_error_term) add_every_error_term(config);
  return config;
}

void add_every_error_term(firmware::ImuConfig& config) {
  using firmware::Q32;
  using firmware::Q62;
  config.enabled_terms = firmware::kAllErrorTerms;
  for (firmware::SensorErrors* sensor : {&config.gyro, &config.accel}) {
    for (auto& axis : sensor->axes) {
      axis.bias_instability[0] = {Q32::from_ratio(1, 10000), Q32::from_int(100)};
      axis.turn_on_bias_sigma = Q32::from_ratio(1, 1000);
      axis.bias_per_degc = Q32::from_ratio(1, 100000);
    }
    sensor->scale_factor_ppm = {300, -200, 100};
    sensor->misalignment[0][1] = Q62::from_raw(std::int64_t{1} << 52);
    sensor->misalignment[2][0] = Q62::from_raw(-(std::int64_t{1} << 51));
  }
  config.gyro.g_sensitivity[0][2] = Q62::from_raw(std::int64_t{1} << 50);
  config.temperature = {Q32::from_int(20), Q32::from_int(40), Q32::from_int(600), Q32::from_int(25)};
  config.clock_drift_ppm = Q32::from_int(50);
}

}  // namespace vimu::boards
