#pragma once
// The sensor error model of one 3-axis sensor (gyro or accelerometer). Per axis and in SI
// units: white noise (optionally through the sensor's output moving average), angle (or
// velocity) white noise, bias random walk, Gauss-Markov processes, sinusoids, turn-on bias,
// temperature coefficient of bias; per sensor: scale factor and misalignment (one 3x3
// matrix), gyro g-sensitivity, and the sensor's own output resolution. The wire's rounding
// and saturation belong to the output stage (imu_emulator.hpp).
//
// Each per-axis term is discretized at sample period dt = 1 / rate so that the discrete process
// has exactly the stationary sigma and correlation time asked for; its formula is at the top of
// its file (firmware/src/errors/terms/). The sensor-wide terms (matrices, output resolution)
// are the model's own (error_model.cpp).
//
// Random streams: every (sensor, axis, term slot) has its own stream, numbered once and for
// all (stream_id below), so adding a term, or a slot to the table, leaves every other
// term's draws bit-identical.
#include <array>
#include <cstdint>
#include <tuple>

#include "vimu/firmware/math/divide.hpp"
#include "vimu/firmware/math/fixed_point.hpp"
#include "vimu/firmware/math/random.hpp"
#include "vimu/protocol/error_terms.hpp"

namespace vimu::firmware {

inline constexpr std::size_t kMaxGaussMarkovTerms = protocol::kMaxGaussMarkovTerms;
inline constexpr std::size_t kMaxSinusoids = protocol::kMaxSinusoids;
inline constexpr std::size_t kMaxOscillations = protocol::kMaxOscillations;
inline constexpr std::uint8_t kMaxOutputFilterSamples = protocol::kMaxOutputFilterSamples;

// Which terms are on. A term that is off draws nothing, so switching one term leaves every
// other term's random draws unchanged.
// The per-axis terms' bits are the term table's (protocol/error_terms.hpp); the sensor-wide
// ones are the firmware's own.
enum ErrorTerm : std::uint32_t {
  kWhiteNoise = protocol::switch_mask(protocol::AxisTerm::WhiteNoise),
  kBiasRandomWalk = protocol::switch_mask(protocol::AxisTerm::BiasRandomWalk),
  kBiasInstability = protocol::switch_mask(protocol::AxisTerm::GaussMarkov),
  kTurnOnBias = protocol::switch_mask(protocol::AxisTerm::TurnOnBiasSigma),
  kScaleMisalignment = 1U << 4,
  kGSensitivity = 1U << 5,
  kTemperatureBias = 1U << 6,
  kQuantization = 1U << 7,
  kSaturation = 1U << 8,
  kClockDrift = 1U << 9,
  kSinusoids = protocol::switch_mask(protocol::AxisTerm::Sinusoids),
  kQuantizationNoise = protocol::switch_mask(protocol::AxisTerm::QuantizationNoise),   // the Q term (white noise of the integrated output)
  kOscillations = protocol::switch_mask(protocol::AxisTerm::Oscillations),             // narrow-band noise (OscillationTerm)
  kNonlinearity = protocol::switch_mask(protocol::AxisTerm::SecondOrderNonlinearity),  // k2 x^2
  kAllErrorTerms = (1U << 14) - 1U,
};
// The bits are part of the configuration's meaning (INFO's config hash, saved configurations).
static_assert(kWhiteNoise == 1U << 0 && kBiasRandomWalk == 1U << 1 && kBiasInstability == 1U << 2 && kTurnOnBias == 1U << 3 &&
                  kSinusoids == 1U << 10 && kQuantizationNoise == 1U << 11 && kOscillations == 1U << 12,
              "error-term bits are fixed");

struct GaussMarkovTerm {
  Q32 sigma{};               // stationary standard deviation, rad/s or m/s^2
  Q32 correlation_time_s{};  // tau; zero disables this term
};

struct SinusoidTerm {
  Q32 amplitude{};     // rad/s or m/s^2; zero disables this term
  Q32 frequency_hz{};  // below half the output rate
};

struct OscillationTerm {
  Q32 sigma{};               // stationary standard deviation, rad/s or m/s^2; zero disables this term
  Q32 frequency_hz{};        // centre frequency, below half the output rate
  Q32 correlation_time_s{};  // tau of the envelope: bandwidth 1 / (pi tau) Hz (full width at half power)
};

struct AxisErrors {
  Q32 white_noise_density{};              // N: rad/s/sqrt(Hz) or m/s^2/sqrt(Hz)
  std::uint8_t white_filter_samples = 1;  // the output's moving average over 1..4 samples (shapes N)
  Q32 quantization_noise{};               // Q: rad (gyro) or m/s (accel)
  Q32 bias_random_walk_density{};         // K: rad/s^2/sqrt(Hz) or m/s^3/sqrt(Hz)
  std::array<GaussMarkovTerm, kMaxGaussMarkovTerms> bias_instability{};
  std::array<SinusoidTerm, kMaxSinusoids> sinusoids{};
  std::array<OscillationTerm, kMaxOscillations> oscillations{};
  Q32 turn_on_bias_sigma{};         // a seeded constant drawn once: rad/s or m/s^2
  Q32 turn_on_bias_offset{};        // plus a fixed, known part
  Q32 bias_per_degc{};              // temperature coefficient: rad/s/degC or m/s^2/degC
  Q32 second_order_nonlinearity{};  // k2: 1/(rad/s) or 1/(m/s^2); adds k2 x^2 of the sensed x
};

// Where each single-valued term of the term table (protocol::single_value) is in AxisErrors: a
// device profile's values are converted through it. `hashed_when_set`: a term added after the
// configuration hash was fixed enters it only when its value is not zero (and with it its
// switch), so every earlier configuration keeps its hash (imu_emulator.cpp).
struct AxisScalarField {
  protocol::AxisTerm term;
  Q32 AxisErrors::*field;
  bool hashed_when_set;
};
inline constexpr std::array<AxisScalarField, 6> kAxisScalarFields{{
    {protocol::AxisTerm::WhiteNoise, &AxisErrors::white_noise_density, false},
    {protocol::AxisTerm::QuantizationNoise, &AxisErrors::quantization_noise, false},
    {protocol::AxisTerm::BiasRandomWalk, &AxisErrors::bias_random_walk_density, false},
    {protocol::AxisTerm::TurnOnBiasSigma, &AxisErrors::turn_on_bias_sigma, false},
    {protocol::AxisTerm::BiasOffset, &AxisErrors::turn_on_bias_offset, false},
    {protocol::AxisTerm::SecondOrderNonlinearity, &AxisErrors::second_order_nonlinearity, true},
}};
// The switches every configuration hash includes (the later ones: with their term's value).
inline constexpr std::uint32_t kSwitchesAlwaysHashed = (1U << 13) - 1U;

struct SensorErrors {
  std::array<AxisErrors, 3> axes{};
  // Measured = M * truth, M = I + diag(scale_factor_ppm) * 1e-6 + misalignment (off-diagonal,
  // dimensionless, e.g. 1e-3 for 1 mrad). Diagonal entries of `misalignment` are ignored.
  std::array<std::int32_t, 3> scale_factor_ppm{};
  std::array<std::array<Q62, 3>, 3> misalignment{};
  // Gyro only: rad/s per m/s^2 of specific force (row = gyro axis).
  std::array<std::array<Q62, 3>, 3> g_sensitivity{};
  // The sensor's own resolution: outputs are rounded to multiples of it (with kQuantization;
  // zero: none, the wire's resolution only). rad/s or m/s^2.
  Q32 output_lsb{};
};

// The random streams: one per (sensor, axis, term slot). A stream is the seed's generator
// jumped (id + 1) times. Ids 0-35 are the first six slots of every axis (sensor * 18 +
// axis * 6 + slot), as they always were; each further group of six slots takes the next 36
// ids. A new term takes the next free slot: no other stream moves.
enum class NoiseSlot : std::uint8_t {
  White = 0,
  RandomWalk = 1,
  TurnOn = 2,
  GaussMarkov0 = 3,  // GaussMarkov0..5 = 3..8
  Sinusoid0 = 9,
  Quantization = 11,  // Sinusoid0..1 = 9..10
  Oscillation0 = 12,  // Oscillation0..1 = 12..13 (two draws a step each)
  Sinusoid2 = 14,     // Sinusoid2..3 = 14..15
};
inline constexpr std::size_t kSlotsPerAxis = 16;
// The slot of the sinusoid at `position` (0..kMaxSinusoids-1).
constexpr std::size_t sinusoid_slot(std::size_t position) {
  return position < 2 ? static_cast<std::size_t>(NoiseSlot::Sinusoid0) + position
                      : static_cast<std::size_t>(NoiseSlot::Sinusoid2) + position - 2;
}
inline constexpr std::size_t kSensors = 2;  // gyro = 0, accel = 1
constexpr std::size_t stream_id(std::size_t sensor, std::size_t axis, std::size_t slot) {
  return (slot / 6) * (kSensors * 3 * 6) + sensor * 18 + axis * 6 + slot % 6;
}
inline constexpr std::size_t kStreamIds = stream_id(kSensors - 1, 2, kSlotsPerAxis - 1) + 1;
static_assert(stream_id(1, 2, 5) == 35 && stream_id(0, 0, 6) == 36 && stream_id(0, 0, 12) == 72 && kStreamIds == 106,
              "stream ids are fixed");
static_assert(static_cast<std::size_t>(NoiseSlot::GaussMarkov0) + kMaxGaussMarkovTerms == static_cast<std::size_t>(NoiseSlot::Sinusoid0));
static_assert(sinusoid_slot(1) + 1 == static_cast<std::size_t>(NoiseSlot::Quantization));
static_assert(static_cast<std::size_t>(NoiseSlot::Quantization) + 1 == static_cast<std::size_t>(NoiseSlot::Oscillation0));
static_assert(static_cast<std::size_t>(NoiseSlot::Oscillation0) + kMaxOscillations == static_cast<std::size_t>(NoiseSlot::Sinusoid2));
static_assert(sinusoid_slot(kMaxSinusoids - 1) + 1 == kSlotsPerAxis);

// Streams are stored only for the slots a configuration draws from, in a pool of this many per
// sensor. The default holds every slot; a board with little RAM lowers it (the Cortex-M image:
// boards/mps2_an386), and a configuration that needs more streams is refused by invalid().
#ifndef VIMU_FIRMWARE_STREAM_POOL
#define VIMU_FIRMWARE_STREAM_POOL 48
#endif
inline constexpr std::size_t kStreamPool = VIMU_FIRMWARE_STREAM_POOL;
// Gauss-Markov terms an axis can have active at once (of the kMaxGaussMarkovTerms slots): the
// discrete coefficients and states are kept for this many. A board lowers it with the pool.
#ifndef VIMU_FIRMWARE_ACTIVE_MARKOV_PER_AXIS
#define VIMU_FIRMWARE_ACTIVE_MARKOV_PER_AXIS 6
#endif
inline constexpr std::size_t kActiveMarkovPerAxis = VIMU_FIRMWARE_ACTIVE_MARKOV_PER_AXIS;
static_assert(kActiveMarkovPerAxis >= 1 && kActiveMarkovPerAxis <= kMaxGaussMarkovTerms);
static_assert(kStreamPool >= 9 && kStreamPool <= 3 * kSlotsPerAxis, "white, walk and turn-on of three axes, at most every slot");
static_assert(3 * kSlotsPerAxis <= 255, "pool indices are bytes");

// The bias processes as they are in the current sample (after its step).
struct SensorBiasState {
  std::array<Q32, 3> turn_on{};
  std::array<Q32, 3> random_walk{};
  std::array<std::array<Q32, kMaxGaussMarkovTerms>, 3> instability{};
  // The bias the sensor adds at this sample (sum of the above plus temperature).
  std::array<Q32, 3> total{};
};

// The per-axis terms. Each term's code (why a configuration is invalid, its per-sample factors,
// its start and its step) is one file, firmware/src/errors/terms/<term>.hpp, only the error
// model's source includes (the draws' tables are too heavy for every includer of this header);
// what it keeps for one axis is its struct here, named after it. AxisTermData lists them in the
// order a sample applies them: the bias terms (summed into the reported bias), then the others.
namespace terms {
struct TurnOnBias;
struct BiasRandomWalk;
struct GaussMarkov;
struct TemperatureBias;
struct Sinusoids;
struct Oscillations;
struct WhiteNoise;
struct QuantizationNoise;
struct SecondOrderNonlinearity;
}  // namespace terms

struct TurnOnBiasAxis {  // its value is in SensorBiasState
  using Term = terms::TurnOnBias;
};
struct BiasRandomWalkAxis {
  using Term = terms::BiasRandomWalk;
  Q32 step_sigma{};
};
struct GaussMarkovAxis {
  using Term = terms::GaussMarkov;
  std::array<Q62, kActiveMarkovPerAxis> decay{};  // phi
  std::array<Q62, kActiveMarkovPerAxis> drive{};  // sqrt(1 - phi^2)
  std::array<Q32, kActiveMarkovPerAxis> sigma{};
  std::array<std::uint8_t, kActiveMarkovPerAxis> position{};  // in AxisErrors::bias_instability
  std::uint8_t count = 0;
  std::array<std::int64_t, kActiveMarkovPerAxis> unit_q59{};  // the unit-variance states
};
struct TemperatureBiasAxis {
  using Term = terms::TemperatureBias;
  Q32 bias_per_degc{};
};
struct SinusoidsAxis {
  using Term = terms::Sinusoids;
  std::array<Q32, kMaxSinusoids> amplitude{};
  std::array<std::uint64_t, kMaxSinusoids> step{};  // phase per sample, 2^64 = one turn
  std::array<std::uint8_t, kMaxSinusoids> position{};
  std::uint8_t count = 0;
  std::array<std::uint64_t, kMaxSinusoids> phase{};
};
struct OscillationsAxis {
  using Term = terms::Oscillations;
  std::array<Q62, kMaxOscillations> cos{};    // phi cos(2 pi f dt)
  std::array<Q62, kMaxOscillations> sin{};    // phi sin(2 pi f dt)
  std::array<Q62, kMaxOscillations> drive{};  // sqrt(1 - phi^2)
  std::array<Q32, kMaxOscillations> sigma{};
  std::array<std::uint8_t, kMaxOscillations> position{};
  std::uint8_t count = 0;
  std::array<std::array<std::int64_t, 2>, kMaxOscillations> unit_q59{};  // re, im
};
struct WhiteNoiseAxis {
  using Term = terms::WhiteNoise;
  Q32 sigma{};
  std::uint8_t filter_samples = 1;
  std::array<Q32, kMaxOutputFilterSamples> history{};  // the last draws, newest first
};
struct QuantizationNoiseAxis {
  using Term = terms::QuantizationNoise;
  Q32 sigma{};
  Q32 previous{};  // the last draw
};
struct SecondOrderNonlinearityAxis {
  using Term = terms::SecondOrderNonlinearity;
  Q32 k2{};
};
using AxisTermData = std::tuple<TurnOnBiasAxis, BiasRandomWalkAxis, GaussMarkovAxis, TemperatureBiasAxis, SinusoidsAxis, OscillationsAxis,
                                WhiteNoiseAxis, QuantizationNoiseAxis, SecondOrderNonlinearityAxis>;

class SensorErrorModel {
 public:
  SensorErrorModel() = default;
  // `seeded` is the generator of the seed; `sensor` picks this sensor's stream ids (0 gyro,
  // 1 accel). The caller checks the errors first (valid()).
  void configure(const SensorErrors& errors, std::uint32_t enabled_terms, std::uint32_t rate_hz, const Xoshiro256& seeded,
                 std::size_t sensor);
  // Why these errors cannot be emulated at this rate (nullptr: they can).
  static const char* invalid(const SensorErrors& errors, std::uint32_t rate_hz, std::uint32_t enabled_terms = kAllErrorTerms);
  // Whether this axis's errors draw from `slot` (one rule for the pool and every draw).
  static bool draws_from(const AxisErrors& axis, std::uint32_t enabled_terms, std::size_t slot);

  // Applies the errors to one truth vector. `specific_force` feeds g-sensitivity (gyro).
  // temperature_offset_degc is T - T_reference. Advances the bias processes by one step.
  std::array<Q32, 3> apply(const std::array<Q32, 3>& truth, const std::array<Q32, 3>& specific_force, Q32 temperature_offset_degc);
  const SensorBiasState& bias() const { return bias_; }

 private:
  // configure() in steps, not inlined into it (see there why).
  VIMU_OWN_FRAME void assign_streams(const SensorErrors& errors, const Xoshiro256& seeded, std::size_t sensor);
  VIMU_OWN_FRAME void configure_matrices(const SensorErrors& errors);
  VIMU_OWN_FRAME void discretize(std::size_t axis, const AxisErrors& in, Q32 sqrt_rate);
  VIMU_OWN_FRAME void start_processes(std::size_t axis, const AxisErrors& in);
  VIMU_OWN_FRAME std::array<Q32, 3> apply_matrices(const std::array<Q32, 3>& truth, const std::array<Q32, 3>& specific_force) const;
  VIMU_OWN_FRAME Q32 apply_axis(std::size_t axis, Q32 value, Q32 temperature_offset_degc);
  std::uint32_t enabled_ = 0;
  std::uint32_t rate_hz_ = 1;
  std::array<AxisTermData, 3> axes_{};
  std::array<std::array<Q62, 3>, 3> matrix_{};  // I + scale + misalignment
  std::array<std::array<Q62, 3>, 3> g_sensitivity_{};
  Q32 output_lsb_{};
  UnsignedDivisor lsb_divisor_{};  // by output_lsb_ (when > 0), without a divide call
  std::array<Xoshiro256, kStreamPool> streams_{};
  std::array<std::array<std::uint8_t, kSlotsPerAxis>, 3> pool_index_{};  // slot -> streams_ (used slots only)
  SensorBiasState bias_{};
};

}  // namespace vimu::firmware
