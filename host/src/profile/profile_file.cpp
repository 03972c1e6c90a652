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

using protocol::AxisTerm;
using protocol::profile_key;

std::set<std::string> axis_keys() {
  std::set<std::string> keys;
  for (const auto& row : protocol::kAxisTermTable) keys.insert(row.profile_key);
  return keys;
}

// A list term of the table, each entry a map of exactly its fields (non-negative numbers; a
// time_s positive), at most the firmware's count: e.g. gauss_markov: [{sigma: 1e-4, time_s: 100}].
template <std::size_t Count>
std::vector<std::array<double, Count>> term_list(const YAML::Node& node, const std::string& path, const std::string& where, AxisTerm term) {
  const protocol::AxisTermRow& row = protocol::axis_term(term);
  static_assert(Count <= protocol::kMaxTermFields);
  std::vector<std::array<double, Count>> terms;
  const YAML::Node list = node[row.profile_key];
  if (!list) return terms;
  const auto names = row.field_names;
  std::string expected;
  for (std::size_t k = 0; k < Count; ++k) expected += (expected.empty() ? "" : ", ") + std::string(names[k]);
  const std::string key = where + "." + row.profile_key;
  if (!list.IsSequence()) fail(path, key, "expected a list of {" + expected + "}");
  if (list.size() > row.most) fail(path, key, fmt::format("{} terms; the firmware has {} per axis", list.size(), row.most));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = fmt::format("{}[{}]", key, i);
    check_keys(list[i], std::set<std::string>(names.begin(), names.begin() + Count), path, item);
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

double signed_number(const YAML::Node& node, const std::string& path, const std::string& key) {
  double value = 0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(path, key, "not a number");
  }
  if (!std::isfinite(value)) fail(path, key, "not a finite number");
  return value;
}

ProfileAxis load_axis(const YAML::Node& node, const std::string& path, const std::string& where) {
  check_keys(node, axis_keys(), path, where);
  ProfileAxis axis;
  for (const protocol::AxisTermRow& row : protocol::kAxisTermTable) {
    const YAML::Node value = node[row.profile_key];
    if (!single_value(row) || !value) continue;
    const std::string key = where + "." + row.profile_key;
    axis.value(row.term) = row.signed_value ? signed_number(value, path, key) : non_negative(value, path, key);
  }
  if (const char* key = profile_key(AxisTerm::OutputFilter); node[key]) {
    axis.output_filter_samples = whole(node[key], path, where + "." + key, 1, protocol::kMaxOutputFilterSamples);
  }
  for (const auto& v : term_list<2>(node, path, where, AxisTerm::GaussMarkov)) axis.gauss_markov.push_back({v[0], v[1]});
  for (const auto& v : term_list<2>(node, path, where, AxisTerm::Sinusoids)) axis.sinusoids.push_back({v[0], v[1]});
  for (const auto& v : term_list<3>(node, path, where, AxisTerm::Oscillations)) axis.oscillations.push_back({v[0], v[1], v[2]});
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

void emit_value(YAML::Emitter& out, AxisTerm term, double value, bool gyro, const std::map<std::string, std::string>& comments) {
  emit_value(out, profile_key(term), value, protocol::unit_text(protocol::axis_term(term).unit, gyro), comments);
}

// A list term as term_list reads it, one flow map per line with its fields' units (s for a
// time_s, Hz for a frequency_hz) and, where given, comments["key[i]"]; nothing when empty.
template <std::size_t Count>
void emit_term_list(YAML::Emitter& out, AxisTerm term, const std::vector<std::array<double, Count>>& rows, bool gyro,
                    const std::map<std::string, std::string>& comments) {
  if (rows.empty()) return;
  const protocol::AxisTermRow& row = protocol::axis_term(term);
  std::string field_units;
  for (std::size_t k = 0; k < Count; ++k) {
    const std::string name = row.field_names[k];
    const bool time = name.ends_with("_s"), frequency = name.ends_with("_hz");
    field_units += (k == 0 ? "" : ", ") + std::string(time ? "s" : frequency ? "Hz" : protocol::unit_text(row.unit, gyro));
  }
  out << YAML::Key << row.profile_key << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out << YAML::Flow << YAML::BeginMap;
    for (std::size_t k = 0; k < Count; ++k) out << YAML::Key << row.field_names[k] << YAML::Value << rows[i][k];
    out << YAML::EndMap;
    const auto comment = comments.find(fmt::format("{}[{}]", row.profile_key, i));
    out << YAML::Comment(field_units + "; " + (comment == comments.end() ? std::string() : comment->second));
  }
  out << YAML::EndSeq;
}

// Terms an axis does not have are left out (the loader reads them as off), N always: a profile
// without white noise says so. In the table's order.
void emit_axis(YAML::Emitter& out, const ProfileAxis& axis, bool gyro) {
  out << YAML::BeginMap;
  std::vector<std::array<double, 2>> gauss_markov, sinusoids;
  std::vector<std::array<double, 3>> oscillations;
  for (const auto& t : axis.gauss_markov) gauss_markov.push_back({t.sigma, t.time_s});
  for (const auto& t : axis.sinusoids) sinusoids.push_back({t.amplitude, t.frequency_hz});
  for (const auto& t : axis.oscillations) oscillations.push_back({t.sigma, t.frequency_hz, t.time_s});
  for (const protocol::AxisTermRow& row : protocol::kAxisTermTable) {
    if (single_value(row)) {
      const double value = axis.value(row.term);
      if (value != 0 || row.term == AxisTerm::WhiteNoise) emit_value(out, row.term, value, gyro, axis.comments);
    } else if (row.term == AxisTerm::OutputFilter && axis.output_filter_samples > 1) {
      out << YAML::Key << row.profile_key << YAML::Value << axis.output_filter_samples
          << YAML::Comment("the white noise through the output's moving average over this many samples");
    } else if (row.term == AxisTerm::GaussMarkov) {
      emit_term_list<2>(out, row.term, gauss_markov, gyro, axis.comments);
    } else if (row.term == AxisTerm::Sinusoids) {
      emit_term_list<2>(out, row.term, sinusoids, gyro, axis.comments);
    } else if (row.term == AxisTerm::Oscillations) {
      emit_term_list<3>(out, row.term, oscillations, gyro, axis.comments);
    }
  }
  out << YAML::EndMap;
}

void emit_sensor(YAML::Emitter& out, const char* name, const ProfileSensor& sensor, bool gyro) {
  out << YAML::Key << name << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "output_lsb" << YAML::Value << sensor.output_lsb
      << YAML::Comment(std::string(protocol::unit_text(protocol::TermUnit::Value, gyro)) +
                       "; outputs rounded to multiples of it (0: none)" +
                       (sensor.output_lsb_comment.empty() ? "" : "; " + sensor.output_lsb_comment));
  for (std::size_t i = 0; i < 3; ++i) {
    out << YAML::Key << kAxisKeys[i] << YAML::Value;
    emit_axis(out, sensor.axes[i], gyro);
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
  emit_sensor(out, "gyro", p.gyro, true);
  emit_sensor(out, "accel", p.accel, false);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace vimu::host::profile
