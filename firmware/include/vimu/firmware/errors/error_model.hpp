#pragma once
// The sensor error model of one 3-axis sensor (gyro or accelerometer). Per axis and in SI
// units: white noise, bias random walk, bias instability (a sum of first-order
// Gauss-Markov processes), turn-on bias, temperature coefficient of bias; per sensor:
// scale factor and misalignment (one 3x3 matrix), gyro g-sensitivity. Quantization and
// saturation belong to the output stage (imu_emulator.hpp).
//
// Continuous to discrete, at sample period dt = 1 / rate:
//   white noise of density N:   per-sample sigma = N * sqrt(rate)
//   bias random walk of K:      per-step sigma   = K * sqrt(dt) = K / sqrt(rate)
//   Gauss-Markov (sigma, tau):  b[k+1] = phi b[k] + sigma sqrt(1 - phi^2) w[k], phi = exp(-dt / tau)
// so the discrete process has exactly the stationary sigma and correlation time asked for.
#include <array>
#include <cstdint>

#include "vimu/firmware/math/fixed_point.hpp"
#include "vimu/firmware/math/random.hpp"

namespace vimu::firmware {

inline constexpr std::size_t kMaxGaussMarkovTerms = 3;

// Which terms are on. A term that is off draws nothing, so switching one term leaves every
// other term's random draws unchanged.
enum ErrorTerm : std::uint32_t {
  kWhiteNoise = 1U << 0,
  kBiasRandomWalk = 1U << 1,
  kBiasInstability = 1U << 2,
  kTurnOnBias = 1U << 3,
  kScaleMisalignment = 1U << 4,
  kGSensitivity = 1U << 5,
  kTemperatureBias = 1U << 6,
  kQuantization = 1U << 7,
  kSaturation = 1U << 8,
  kClockDrift = 1U << 9,
  kAllErrorTerms = (1U << 10) - 1U,
};

struct GaussMarkovTerm {
  Q32 sigma{};                 // stationary standard deviation, rad/s or m/s^2
  Q32 correlation_time_s{};    // tau; zero disables this term
};

struct AxisErrors {
  Q32 white_noise_density{};         // N: rad/s/sqrt(Hz) or m/s^2/sqrt(Hz)
  Q32 bias_random_walk_density{};    // K: rad/s^2/sqrt(Hz) or m/s^3/sqrt(Hz)
  std::array<GaussMarkovTerm, kMaxGaussMarkovTerms> bias_instability{};
  Q32 turn_on_bias_sigma{};          // a seeded constant drawn once: rad/s or m/s^2
  Q32 turn_on_bias_offset{};         // plus a fixed, known part
  Q32 bias_per_degc{};               // temperature coefficient: rad/s/degC or m/s^2/degC
};

struct SensorErrors {
  std::array<AxisErrors, 3> axes{};
  // Measured = M * truth, M = I + diag(scale_factor_ppm) * 1e-6 + misalignment (off-diagonal,
  // dimensionless, e.g. 1e-3 for 1 mrad). Diagonal entries of `misalignment` are ignored.
  std::array<std::int32_t, 3> scale_factor_ppm{};
  std::array<std::array<Q62, 3>, 3> misalignment{};
  // Gyro only: rad/s per m/s^2 of specific force (row = gyro axis).
  std::array<std::array<Q62, 3>, 3> g_sensitivity{};
};

// The random streams of one sensor: one per (axis, term), fixed numbering.
enum class NoiseStream : std::uint8_t { White = 0, RandomWalk = 1, TurnOn = 2, Instability0 = 3 };
inline constexpr std::size_t kStreamsPerAxis = 3 + kMaxGaussMarkovTerms;

// The bias processes as they are in the current sample (after its step).
struct SensorBiasState {
  std::array<Q32, 3> turn_on{};
  std::array<Q32, 3> random_walk{};
  std::array<std::array<Q32, kMaxGaussMarkovTerms>, 3> instability{};
  // The bias the sensor adds at this sample (sum of the above plus temperature).
  std::array<Q32, 3> total{};
};

class SensorErrorModel {
 public:
  SensorErrorModel() = default;
  // rng_base is advanced (jumped) once per stream; streams are in fixed order.
  void configure(const SensorErrors& errors, std::uint32_t enabled_terms, std::uint32_t rate_hz, Xoshiro256& rng_base);

  // Applies the errors to one truth vector. `specific_force` feeds g-sensitivity (gyro).
  // temperature_offset_degc is T - T_reference. Advances the bias processes by one step.
  std::array<Q32, 3> apply(const std::array<Q32, 3>& truth, const std::array<Q32, 3>& specific_force,
                           Q32 temperature_offset_degc);
  const SensorBiasState& bias() const { return bias_; }

 private:
  struct AxisDiscrete {
    Q32 white_sigma{};
    Q32 walk_step_sigma{};
    std::array<Q62, kMaxGaussMarkovTerms> markov_decay{};   // phi
    std::array<Q32, kMaxGaussMarkovTerms> markov_drive{};   // sigma sqrt(1 - phi^2)
    std::uint8_t markov_terms = 0;
    Q32 bias_per_degc{};
  };
  std::uint32_t enabled_ = 0;
  std::array<AxisDiscrete, 3> axes_{};
  std::array<std::array<Q62, 3>, 3> matrix_{};        // I + scale + misalignment
  std::array<std::array<Q62, 3>, 3> g_sensitivity_{};
  std::array<std::array<Xoshiro256, kStreamsPerAxis>, 3> streams_{};
  SensorBiasState bias_{};
};

}  // namespace vimu::firmware
