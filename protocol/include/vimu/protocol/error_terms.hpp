#pragma once
// The error terms of one axis of the emulated IMU, as one table: each row is a term's key in a
// device profile, the firmware's switch that turns it on, its IEEE Std 952 letter, the unit of
// its values, how many an axis holds, the fields of a list entry and whether a single value may
// be negative. The emulator (firmware) sizes its tables by the counts; every reader and writer
// of a device profile (host, tools) takes its keys, units and limits from here: they live here
// because protocol is the one layer both depend on. A new term is a row here, its code in the
// firmware (firmware/src/errors/terms/) and its field in the firmware's AxisErrors.
#include <array>
#include <cstddef>
#include <cstdint>

namespace vimu::protocol {

enum class AxisTerm : std::uint8_t {
  WhiteNoise,               // N
  OutputFilter,             // the white noise through the output's moving average
  QuantizationNoise,        // Q
  BiasRandomWalk,           // K
  GaussMarkov,              // correlated bias processes
  Sinusoids,                // periodic disturbances
  Oscillations,             // narrow-band noise
  TurnOnBiasSigma,          // a seeded constant per run
  BiasOffset,               // a fixed, known bias
  SecondOrderNonlinearity,  // k2 x^2 of the sensed value
};
inline constexpr std::size_t kAxisTerms = 10;

// What a term's numbers are, per sensor (gyro, accel): the profile writes the unit beside them.
enum class TermUnit : std::uint8_t {
  Density,   // rad/s/sqrt(Hz), m/s^2/sqrt(Hz)
  Angle,     // rad, m/s (the integrated output)
  Walk,      // rad/s^2/sqrt(Hz), m/s^3/sqrt(Hz)
  Value,     // rad/s, m/s^2
  Samples,   // a whole number of samples
  PerValue,  // 1/(rad/s), 1/(m/s^2)
};
inline constexpr std::size_t kTermUnits = 6;
// Each unit's text for the gyro and the accelerometer, by TermUnit.
inline constexpr std::array<std::array<const char*, 2>, kTermUnits> kTermUnitText{{
    {"rad/s/sqrt(Hz)", "m/s^2/sqrt(Hz)"},
    {"rad", "m/s"},
    {"rad/s^2/sqrt(Hz)", "m/s^3/sqrt(Hz)"},
    {"rad/s", "m/s^2"},
    {"samples", "samples"},
    {"1/(rad/s)", "1/(m/s^2)"},
}};
constexpr const char* unit_text(TermUnit unit, bool gyro) { return kTermUnitText[static_cast<std::size_t>(unit)][gyro ? 0 : 1]; }

inline constexpr std::size_t kMaxTermFields = 3;
struct AxisTermRow {
  AxisTerm term;
  const char* profile_key;  // the key in a profile's axis map
  std::uint8_t switch_bit;  // the firmware's ErrorTerm bit that turns the term on
  char allan_letter;        // IEEE Std 952's letter, 0 for none
  TermUnit unit;            // of the value, or of a list entry's first field
  std::uint8_t most;        // a single value: 1; a list: the firmware's entries per axis
  std::uint8_t fields;      // a list entry's fields (0: a single value)
  std::array<const char*, kMaxTermFields> field_names;
  bool signed_value = false;  // a single value that may be negative (the others may not)
};

inline constexpr std::array<AxisTermRow, kAxisTerms> kAxisTermTable{{
    {AxisTerm::WhiteNoise, "white_noise_density", 0, 'N', TermUnit::Density, 1, 0, {}},
    {AxisTerm::OutputFilter, "output_filter_samples", 0, 0, TermUnit::Samples, 4, 0, {}},
    {AxisTerm::QuantizationNoise, "quantization_noise", 11, 'Q', TermUnit::Angle, 1, 0, {}},
    {AxisTerm::BiasRandomWalk, "bias_random_walk", 1, 'K', TermUnit::Walk, 1, 0, {}},
    {AxisTerm::GaussMarkov, "gauss_markov", 2, 0, TermUnit::Value, 6, 2, {"sigma", "time_s", nullptr}},
    {AxisTerm::Sinusoids, "sinusoids", 10, 0, TermUnit::Value, 4, 2, {"amplitude", "frequency_hz", nullptr}},
    {AxisTerm::Oscillations, "oscillations", 12, 0, TermUnit::Value, 2, 3, {"sigma", "frequency_hz", "time_s"}},
    {AxisTerm::TurnOnBiasSigma, "turn_on_bias_sigma", 3, 0, TermUnit::Value, 1, 0, {}},
    {AxisTerm::BiasOffset, "bias_offset", 3, 0, TermUnit::Value, 1, 0, {}, true},
    {AxisTerm::SecondOrderNonlinearity, "second_order_nonlinearity", 13, 0, TermUnit::PerValue, 1, 0, {}, true},
}};

constexpr const AxisTermRow& axis_term(AxisTerm term) { return kAxisTermTable[static_cast<std::size_t>(term)]; }
constexpr const char* profile_key(AxisTerm term) { return axis_term(term).profile_key; }
constexpr std::uint32_t switch_mask(AxisTerm term) { return 1U << axis_term(term).switch_bit; }
// A row that is one number (not a list, not the output filter's whole number of samples).
constexpr bool single_value(const AxisTermRow& row) { return row.fields == 0 && row.unit != TermUnit::Samples; }
constexpr bool table_in_order() {
  for (std::size_t i = 0; i < kAxisTerms; ++i) {
    if (static_cast<std::size_t>(kAxisTermTable[i].term) != i) return false;
  }
  return true;
}
static_assert(table_in_order(), "a row's position is its term");

inline constexpr std::size_t kMaxGaussMarkovTerms = axis_term(AxisTerm::GaussMarkov).most;
inline constexpr std::size_t kMaxSinusoids = axis_term(AxisTerm::Sinusoids).most;
inline constexpr std::size_t kMaxOscillations = axis_term(AxisTerm::Oscillations).most;
inline constexpr std::uint8_t kMaxOutputFilterSamples = axis_term(AxisTerm::OutputFilter).most;  // the moving average, in samples

}  // namespace vimu::protocol
