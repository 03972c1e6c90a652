#include "vimu/host/profile/profile_file.hpp"

#include <array>
#include <cmath>
#include <set>
#include <stdexcept>

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include "vimu/protocol/error_terms.hpp"

namespace vimu::host::profile {
namespace {

struct Units {
  const char* density;
  const char* angle;  // Q
  const char* walk;
  const char* value;
};
constexpr Units kGyroUnits{"rad/s/sqrt(Hz)", "rad", "rad/s^2/sqrt(Hz)", "rad/s"};
constexpr Units kAccelUnits{"m/s^2/sqrt(Hz)", "m/s", "m/s^3/sqrt(Hz)", "m/s^2"};

[[noreturn]] void fail(const std::string& path, const std::string& key, const std::string& problem) {
  throw std::runtime_error(path + ": " + key + ": " + problem);
}

void check_keys(const YAML::Node& node, const std::set<std::string>& allowed, const std::string& path, const std::string& where) {
  if (!node.IsMap()) fail(path, where, "expected a map");
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    if (allowed.count(key) == 0) {
      std::string list;
      for (const std::string& name : allowed) list += (list.empty() ? "" : ", ") + name;
      fail(path, where.empty() ? key : where + "." + key, "unknown key (expected one of " + list + ")");
    }
  }
}

double non_negative(const YAML::Node& node, const std::string& path, const std::string& key) {
  double value = 0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(path, key, "not a number: '" + node.as<std::string>("") + "'");
  }
  if (!std::isfinite(value)) fail(path, key, "not a finite number");
  if (value < 0) fail(path, key, fmt::format("{} is negative", value));
  return value;
}

std::uint32_t whole(const YAML::Node& node, const std::string& path, const std::string& key, std::uint32_t low, std::uint32_t high) {
  const double value = non_negative(node, path, key);
  if (value != std::floor(value) || value < low || value > high)
    fail(path, key, fmt::format("must be a whole number in {}..{}", low, high));
  return static_cast<std::uint32_t>(value);
}

// A list of terms, each a map of exactly `names` (non-negative numbers; a time_s positive),
// at most `most` of them: e.g. gauss_markov: [{sigma: 1e-4, time_s: 100}].
template <std::size_t Count>
std::vector<std::array<double, Count>> term_list(const YAML::Node& node, const std::string& path, const std::string& where,
                                                 const char* list_key, std::size_t most, const std::array<const char*, Count>& names) {
  std::vector<std::array<double, Count>> terms;
  const YAML::Node list = node[list_key];
  if (!list) return terms;
  std::string expected;
  for (const char* name : names) expected += (expected.empty() ? "" : ", ") + std::string(name);
  const std::string key = where + "." + list_key;
  if (!list.IsSequence()) fail(path, key, "expected a list of {" + expected + "}");
  if (list.size() > most) fail(path, key, fmt::format("{} terms; the firmware has {} per axis", list.size(), most));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = fmt::format("{}[{}]", key, i);
    check_keys(list[i], std::set<std::string>(names.begin(), names.end()), path, item);
    std::array<double, Count> values{};
    for (std::size_t k = 0; k < Count; ++k) {
      if (!list[i][names[k]]) fail(path, item, "needs " + expected);
      values[k] = non_negative(list[i][names[k]], path, item + "." + names[k]);
      if (std::string(names[k]) == "time_s" && !(values[k] > 0)) fail(path, item + ".time_s", "must be positive");
    }
    terms.push_back(values);
  }
  return terms;
}

ProfileAxis load_axis(const YAML::Node& node, const std::string& path, const std::string& where) {
  check_keys(node,
             {"white_noise_density", "output_filter_samples", "quantization_noise", "bias_random_walk", "gauss_markov", "sinusoids",
              "oscillations", "turn_on_bias_sigma", "bias_offset"},
             path, where);
  ProfileAxis axis;
  auto number = [&](const char* key, double& target) {
    if (node[key]) target = non_negative(node[key], path, where + "." + key);
  };
  number("white_noise_density", axis.white_noise_density);
  number("quantization_noise", axis.quantization_noise);
  number("bias_random_walk", axis.bias_random_walk);
  number("turn_on_bias_sigma", axis.turn_on_bias_sigma);
  if (node["bias_offset"]) {
    const std::string key = where + ".bias_offset";
    double value = 0;
    try {
      value = node["bias_offset"].as<double>();
    } catch (const YAML::Exception&) {
      fail(path, key, "not a number");
    }
    if (!std::isfinite(value)) fail(path, key, "not a finite number");
    axis.bias_offset = value;
  }
  if (node["output_filter_samples"]) {
    axis.output_filter_samples =
        whole(node["output_filter_samples"], path, where + ".output_filter_samples", 1, protocol::kMaxOutputFilterSamples);
  }
  for (const auto& v : term_list<2>(node, path, where, "gauss_markov", protocol::kMaxGaussMarkovTerms, {"sigma", "time_s"})) {
    axis.gauss_markov.push_back({v[0], v[1]});
  }
  for (const auto& v : term_list<2>(node, path, where, "sinusoids", protocol::kMaxSinusoids, {"amplitude", "frequency_hz"})) {
    axis.sinusoids.push_back({v[0], v[1]});
  }
  for (const auto& v : term_list<3>(node, path, where, "oscillations", protocol::kMaxOscillations, {"sigma", "frequency_hz", "time_s"})) {
    axis.oscillations.push_back({v[0], v[1], v[2]});
  }
  return axis;
}

ProfileSensor load_sensor(const YAML::Node& node, const std::string& path, const std::string& where) {
  check_keys(node, {"output_lsb", "all", "x", "y", "z"}, path, where);
  ProfileSensor sensor;
  if (node["output_lsb"]) sensor.output_lsb = non_negative(node["output_lsb"], path, where + ".output_lsb");
  if (node["all"]) {
    if (node["x"] || node["y"] || node["z"]) fail(path, where, "give 'all' or each of x, y, z, not both");
    const ProfileAxis axis = load_axis(node["all"], path, where + ".all");
    sensor.axes = {axis, axis, axis};
    return sensor;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    if (!node[kAxisKeys[i]]) fail(path, where + "." + kAxisKeys[i], "missing (give x, y and z, or 'all')");
    sensor.axes[i] = load_axis(node[kAxisKeys[i]], path, where + "." + kAxisKeys[i]);
  }
  return sensor;
}

// One value with its unit and, where given, how it was found (comments[key]).
void emit_value(YAML::Emitter& out, const std::string& key, double value, const std::string& unit,
                const std::map<std::string, std::string>& comments) {
  out << YAML::Key << key << YAML::Value << value;
  const auto comment = comments.find(key);
  out << YAML::Comment(unit + (comment != comments.end() ? "; " + comment->second : std::string()));
}

// A list of terms as term_list reads it, one flow map per line with its units and, where
// given, comments["key[i]"]; nothing when empty.
template <std::size_t Count>
void emit_term_list(YAML::Emitter& out, const char* key, const std::array<const char*, Count>& names,
                    const std::vector<std::array<double, Count>>& rows, const std::string& units,
                    const std::map<std::string, std::string>& comments) {
  if (rows.empty()) return;
  out << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out << YAML::Flow << YAML::BeginMap;
    for (std::size_t k = 0; k < Count; ++k) out << YAML::Key << names[k] << YAML::Value << rows[i][k];
    out << YAML::EndMap;
    const auto comment = comments.find(fmt::format("{}[{}]", key, i));
    out << YAML::Comment(units + "; " + (comment == comments.end() ? std::string() : comment->second));
  }
  out << YAML::EndSeq;
}

// Terms an axis does not have are left out (the loader reads them as off).
void emit_axis(YAML::Emitter& out, const ProfileAxis& axis, const Units& units) {
  out << YAML::BeginMap;
  emit_value(out, "white_noise_density", axis.white_noise_density, units.density, axis.comments);
  if (axis.output_filter_samples > 1) {
    out << YAML::Key << "output_filter_samples" << YAML::Value << axis.output_filter_samples
        << YAML::Comment("the white noise through the output's moving average over this many samples");
  }
  if (axis.quantization_noise > 0) emit_value(out, "quantization_noise", axis.quantization_noise, units.angle, axis.comments);
  if (axis.bias_random_walk > 0) emit_value(out, "bias_random_walk", axis.bias_random_walk, units.walk, axis.comments);
  std::vector<std::array<double, 2>> gauss_markov, sinusoids;
  std::vector<std::array<double, 3>> oscillations;
  for (const auto& t : axis.gauss_markov) gauss_markov.push_back({t.sigma, t.time_s});
  for (const auto& t : axis.sinusoids) sinusoids.push_back({t.amplitude, t.frequency_hz});
  for (const auto& t : axis.oscillations) oscillations.push_back({t.sigma, t.frequency_hz, t.time_s});
  emit_term_list<2>(out, "gauss_markov", {"sigma", "time_s"}, gauss_markov, std::string(units.value) + ", s", axis.comments);
  emit_term_list<2>(out, "sinusoids", {"amplitude", "frequency_hz"}, sinusoids, std::string(units.value) + ", Hz", axis.comments);
  emit_term_list<3>(out, "oscillations", {"sigma", "frequency_hz", "time_s"}, oscillations, std::string(units.value) + ", Hz, s",
                    axis.comments);
  if (axis.turn_on_bias_sigma > 0) emit_value(out, "turn_on_bias_sigma", axis.turn_on_bias_sigma, units.value, axis.comments);
  if (axis.bias_offset != 0) emit_value(out, "bias_offset", axis.bias_offset, units.value, axis.comments);
  out << YAML::EndMap;
}

void emit_sensor(YAML::Emitter& out, const char* name, const ProfileSensor& sensor, const Units& units) {
  out << YAML::Key << name << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "output_lsb" << YAML::Value << sensor.output_lsb
      << YAML::Comment(std::string(units.value) + "; outputs rounded to multiples of it (0: none)" +
                       (sensor.output_lsb_comment.empty() ? "" : "; " + sensor.output_lsb_comment));
  for (std::size_t i = 0; i < 3; ++i) {
    out << YAML::Key << kAxisKeys[i] << YAML::Value;
    emit_axis(out, sensor.axes[i], units);
  }
  out << YAML::EndMap;
}

}  // namespace

ProfileDescription load_profile_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error("cannot open " + path);
  } catch (const YAML::Exception& error) {
    throw std::runtime_error(path + ": not valid YAML: " + error.what());
  }
  if (!root.IsMap()) throw std::runtime_error(path + ": expected a map (a vimu device profile)");
  check_keys(
      root,
      {"vimu_profile", "name", "description", "rate_hz", "gyro_full_scale_dps", "accel_full_scale_g", "gravity_m_s2", "gyro", "accel"},
      path, "");
  if (!root["vimu_profile"] || root["vimu_profile"].as<std::string>("") != "1") {
    fail(path, "vimu_profile", "missing or not 1 (the format's version)");
  }
  ProfileDescription p;
  if (root["name"]) p.name = root["name"].as<std::string>();
  if (root["description"]) p.description = root["description"].as<std::string>();
  if (!root["rate_hz"]) fail(path, "rate_hz", "missing");
  p.rate_hz = whole(root["rate_hz"], path, "rate_hz", 1, 10000);
  if (root["gyro_full_scale_dps"]) p.gyro_full_scale_dps = whole(root["gyro_full_scale_dps"], path, "gyro_full_scale_dps", 1, 65535);
  if (root["accel_full_scale_g"]) p.accel_full_scale_g = whole(root["accel_full_scale_g"], path, "accel_full_scale_g", 1, 255);
  if (root["gravity_m_s2"]) {
    p.gravity_m_s2 = non_negative(root["gravity_m_s2"], path, "gravity_m_s2");
    if (!(p.gravity_m_s2 > 0 && p.gravity_m_s2 < 100)) fail(path, "gravity_m_s2", "must be in (0, 100)");
  }
  for (const char* sensor : {"gyro", "accel"}) {
    if (!root[sensor]) fail(path, sensor, "missing");
  }
  p.gyro = load_sensor(root["gyro"], path, "gyro");
  p.accel = load_sensor(root["accel"], path, "accel");
  return p;
}

std::string profile_text(const ProfileDescription& p) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  for (const std::string& line : p.header) out << YAML::Comment(line) << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "vimu_profile" << YAML::Value << 1 << YAML::Comment("format version");
  out << YAML::Key << "name" << YAML::Value << p.name;
  out << YAML::Key << "description" << YAML::Value << p.description;
  out << YAML::Key << "rate_hz" << YAML::Value << p.rate_hz;
  out << YAML::Key << "gyro_full_scale_dps" << YAML::Value << p.gyro_full_scale_dps;
  if (!p.gyro_full_scale_comment.empty()) out << YAML::Comment(p.gyro_full_scale_comment);
  out << YAML::Key << "accel_full_scale_g" << YAML::Value << p.accel_full_scale_g;
  if (!p.accel_full_scale_comment.empty()) out << YAML::Comment(p.accel_full_scale_comment);
  out << YAML::Key << "gravity_m_s2" << YAML::Value << p.gravity_m_s2 << YAML::Comment("the emulated world's gravity");
  emit_sensor(out, "gyro", p.gyro, kGyroUnits);
  emit_sensor(out, "accel", p.accel, kAccelUnits);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace vimu::host::profile
