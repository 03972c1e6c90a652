#include "profile/profile_config.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/core.h>

#include "fixed_point_convert.hpp"
#include "vimu/protocol/error_terms.hpp"
#include "vimu/host/io/number_parse.hpp"
#include "vimu/drivers/text_file.hpp"

namespace vimu::tools {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& key, const std::string& problem) {
  throw std::runtime_error(path + ": " + key + ": " + problem);
}

// A value in Q32.32: refused when the firmware would hold it more than 1 % off (too small
// for 2^-32 or beyond 2^31).
firmware::Q32 representable(double value, const std::string& path, const std::string& key) {
  if (value == 0) return {};
  if (std::fabs(value) >= 2147483648.0) fail(path, key, fmt::format("{} is beyond the firmware's range (2^31)", value));
  const firmware::Q32 q = to_q32(value);
  if (std::fabs(from_q32(q) - value) > 0.01 * std::fabs(value)) {
    fail(path, key, fmt::format("{} is below the firmware's resolution (Q32.32, 2.3e-10): it would be {}", value, from_q32(q)));
  }
  return q;
}

firmware::SensorErrors to_errors(const host::profile::ProfileSensor& sensor, const std::string& path, const std::string& where) {
  firmware::SensorErrors errors;
  errors.output_lsb = representable(sensor.output_lsb, path, where + ".output_lsb");
  for (std::size_t i = 0; i < 3; ++i) {
    const host::profile::ProfileAxis& in = sensor.axes[i];
    firmware::AxisErrors& out = errors.axes[i];
    const std::string key = where + "." + host::profile::kAxisKeys[i];
    for (const firmware::AxisScalarField& scalar : firmware::kAxisScalarFields) {
      out.*scalar.field = representable(in.value(scalar.term), path, key + "." + protocol::profile_key(scalar.term));
    }
    out.white_filter_samples = static_cast<std::uint8_t>(in.output_filter_samples);
    for (std::size_t k = 0; k < in.gauss_markov.size(); ++k) {
      const std::string term = fmt::format("{}.gauss_markov[{}]", key, k);
      out.bias_instability[k] = {representable(in.gauss_markov[k].sigma, path, term + ".sigma"),
                                 representable(in.gauss_markov[k].time_s, path, term + ".time_s")};
    }
    for (std::size_t k = 0; k < in.sinusoids.size(); ++k) {
      const std::string term = fmt::format("{}.sinusoids[{}]", key, k);
      out.sinusoids[k] = {representable(in.sinusoids[k].amplitude, path, term + ".amplitude"),
                          representable(in.sinusoids[k].frequency_hz, path, term + ".frequency_hz")};
    }
    for (std::size_t k = 0; k < in.oscillations.size(); ++k) {
      const std::string term = fmt::format("{}.oscillations[{}]", key, k);
      out.oscillations[k] = {representable(in.oscillations[k].sigma, path, term + ".sigma"),
                             representable(in.oscillations[k].frequency_hz, path, term + ".frequency_hz"),
                             representable(in.oscillations[k].time_s, path, term + ".time_s")};
    }
  }
  return errors;
}

// One range of --full-scale, by the command line's number parser.
std::uint32_t whole_range(const std::string& text, const std::string& whole, std::uint32_t most, const char* what) {
  std::uint32_t value = 0;
  const std::string problem = host::io::number_problem(text, host::io::NumberRange<std::uint32_t>{1, most}, value);
  if (!problem.empty()) throw std::runtime_error(fmt::format("--full-scale '{}': the {} range {}", whole, what, problem));
  return value;
}

}  // namespace

firmware::ImuConfig config_from_profile_file(const host::profile::ProfileDescription& p, const std::string& path) {
  firmware::ImuConfig config;
  config.profile_id = 0;
  config.rate_hz = static_cast<std::uint16_t>(p.rate_hz);
  config.gyro_full_scale_dps = static_cast<std::uint16_t>(p.gyro_full_scale_dps);
  config.accel_full_scale_g = static_cast<std::uint8_t>(p.accel_full_scale_g);
  config.gravity_m_s2 = to_q32(p.gravity_m_s2);
  config.gyro = to_errors(p.gyro, path, "gyro");
  config.accel = to_errors(p.accel, path, "accel");
  for (const auto& [name, sensor] : {std::pair{"gyro", &p.gyro}, std::pair{"accel", &p.accel}}) {
    for (std::size_t i = 0; i < 3; ++i) {
      const host::profile::ProfileAxis& axis = sensor->axes[i];
      // A structured binding is captured through a copy (clang before 16 cannot capture one).
      auto below_nyquist = [&, sensor_name = name](double frequency_hz, const std::string& key) {
        if (frequency_hz * 2 >= p.rate_hz) {
          fail(path, fmt::format("{}.{}.{}.frequency_hz", sensor_name, host::profile::kAxisKeys[i], key),
               fmt::format("{} Hz is not below half the rate ({} Hz)", frequency_hz, p.rate_hz / 2.0));
        }
      };
      for (std::size_t k = 0; k < axis.sinusoids.size(); ++k)
        below_nyquist(axis.sinusoids[k].frequency_hz, fmt::format("{}[{}]", protocol::profile_key(protocol::AxisTerm::Sinusoids), k));
      for (std::size_t k = 0; k < axis.oscillations.size(); ++k) {
        below_nyquist(axis.oscillations[k].frequency_hz, fmt::format("{}[{}]", protocol::profile_key(protocol::AxisTerm::Oscillations), k));
      }
    }
  }
  for (const firmware::SensorErrors* errors : {&config.gyro, &config.accel}) {
    if (const char* problem = firmware::SensorErrorModel::invalid(*errors, config.rate_hz); problem != nullptr) {
      throw std::runtime_error(path + ": " + problem);
    }
  }
  return config;
}

void write_profile_file(const std::string& path, const host::profile::ProfileDescription& profile) {
  drivers::write_text_file(path, host::profile::profile_text(profile));
}

host::profile::TwinRanges parse_full_scale(const std::string& text) {
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos) throw std::runtime_error(fmt::format("--full-scale '{}': expected DPS,G (e.g. 300,18)", text));
  return {whole_range(text.substr(0, comma), text, 65535, "gyro (deg/s)"), whole_range(text.substr(comma + 1), text, 255, "accel (g)")};
}

void write_twin_profile(const std::string& path, const std::string& source, const host::io::SeriesInfo& info,
                        const std::vector<host::analysis::ChannelReport>& reports, const host::profile::TwinRanges& ranges,
                        std::FILE* table_out) {
  const host::profile::TwinProfile twin = host::profile::twin_profile(source, info, reports, ranges);
  if (table_out != nullptr) {
    for (const std::string& verdict : twin.verdicts) fmt::print(table_out, "profile{}\n", verdict.substr(1));
  }
  write_profile_file(path, twin.profile);
  if (table_out != nullptr) fmt::print(table_out, "wrote the device profile {}\n", path);
}

}  // namespace vimu::tools
