#include "vimu/firmware/errors/error_model.hpp"

#include <cstdint>

#include "vimu/firmware/math/exp_log.hpp"
#include "vimu/firmware/math/gaussian.hpp"
#include "vimu/firmware/math/trig.hpp"

namespace vimu::firmware {
namespace {

// value / divisor (divisor > 0) to the nearest integer, ties away from zero, for |value| <=
// divisor 2^63 (one int64, or the sum of at most `divisor` of them: both uses). In 64 bits when
// nothing can overflow (nearly always), else one 128 / 64 division (its high word is below the
// divisor by that bound).
Int128 divide_rounding_away(Int128 value, const UnsignedDivisor& by) {
  const auto divisor = static_cast<std::int64_t>(by.divisor());
  const std::int64_t half = divisor / 2;
  constexpr std::int64_t kMax = INT64_MAX;
  if (value >= -(kMax - half) && value <= kMax - half) {
    const auto v = static_cast<std::int64_t>(value);
    return v >= 0 ? by.signed_quotient(v + half) : -by.signed_quotient(-v + half);
  }
  const bool negative = value < 0;
  const Int128 magnitude = (negative ? -value : value) + half;
  const std::uint64_t quotient =
      divide_128_by_64(static_cast<std::uint64_t>(magnitude >> 64), static_cast<std::uint64_t>(magnitude), by.divisor());
  return negative ? -static_cast<Int128>(quotient) : static_cast<Int128>(quotient);
}

// The output filter's lengths as divisors (1..kMaxOutputFilterSamples).
constexpr std::array<UnsignedDivisor, kMaxOutputFilterSamples + 1> kFilterDivisors = [] {
  std::array<UnsignedDivisor, kMaxOutputFilterSamples + 1> table{};
  for (std::size_t k = 1; k < table.size(); ++k) table[k] = UnsignedDivisor{k};
  return table;
}();

// A term with both a size and a correlation time: the ones the model discretizes and draws for.
constexpr bool is_active(const GaussMarkovTerm& term) { return term.correlation_time_s.raw() > 0 && term.sigma.raw() != 0; }
constexpr bool is_active(const OscillationTerm& term) { return term.correlation_time_s.raw() > 0 && term.sigma.raw() != 0; }

constexpr std::int64_t kOneQ62 = std::int64_t{1} << 62;

// sqrt(1 - phi^2): the drive of a first-order process with decay phi that keeps it stationary.
Q62 stationary_drive(Q62 decay) {
  const Int128 one_minus_decay_squared = Int128{kOneQ62} - ((Int128{decay.raw()} * decay.raw()) >> 62);
  return Q62::from_raw(static_cast<std::int64_t>(isqrt(static_cast<UInt128>(one_minus_decay_squared) << 62)));
}
constexpr unsigned kUnitFraction = 59;  // Gauss-Markov unit states: Q59 (|z| < 16)
constexpr std::int64_t kUnitLimitQ59 = INT64_MAX;
// A unit state after a step, held within +-kUnitLimitQ59 (symmetric: -INT64_MAX, not INT64_MIN).
[[gnu::always_inline]] constexpr std::int64_t clamp_unit_q59(Int128 next) {
  return next > kUnitLimitQ59 ? kUnitLimitQ59 : next < -kUnitLimitQ59 ? -kUnitLimitQ59 : static_cast<std::int64_t>(next);
}

Q32 draw(Xoshiro256& rng, Q32 sigma) { return multiply<32>(sigma, standard_normal(rng)); }

// A standard normal draw as a Q59 unit value.
std::int64_t unit_draw_q59(Xoshiro256& rng) { return standard_normal(rng).raw() * (std::int64_t{1} << (kUnitFraction - 32)); }

bool negative(Q32 value) { return value.raw() < 0; }

}  // namespace

bool SensorErrorModel::draws_from(const AxisErrors& axis, std::uint32_t enabled_terms, std::size_t slot) {
  auto on = [&](std::uint32_t term) { return (enabled_terms & term) != 0; };
  const std::size_t markov = static_cast<std::size_t>(NoiseSlot::GaussMarkov0);
  const std::size_t oscillation = static_cast<std::size_t>(NoiseSlot::Oscillation0);
  if (slot == static_cast<std::size_t>(NoiseSlot::White)) return on(kWhiteNoise);
  if (slot == static_cast<std::size_t>(NoiseSlot::RandomWalk)) return on(kBiasRandomWalk);
  if (slot == static_cast<std::size_t>(NoiseSlot::TurnOn)) return on(kTurnOnBias);
  if (slot == static_cast<std::size_t>(NoiseSlot::Quantization)) return on(kQuantizationNoise) && axis.quantization_noise.raw() != 0;
  if (slot >= markov && slot < markov + kMaxGaussMarkovTerms) {
    const GaussMarkovTerm& term = axis.bias_instability[slot - markov];
    return on(kBiasInstability) && is_active(term);
  }
  for (std::size_t position = 0; position < kMaxSinusoids; ++position) {
    if (slot == sinusoid_slot(position)) return on(kSinusoids) && axis.sinusoids[position].amplitude.raw() != 0;
  }
  if (slot >= oscillation && slot < oscillation + kMaxOscillations) {
    const OscillationTerm& term = axis.oscillations[slot - oscillation];
    return on(kOscillations) && is_active(term);
  }
  return false;
}

const char* SensorErrorModel::invalid(const SensorErrors& errors, std::uint32_t rate_hz, std::uint32_t enabled_terms) {
  std::size_t streams = 0;
  for (const AxisErrors& axis : errors.axes) {
    for (std::size_t slot = 0; slot < kSlotsPerAxis; ++slot) streams += draws_from(axis, enabled_terms, slot) ? 1U : 0U;
  }
  if (streams > kStreamPool) return "more random noise terms than this build's stream pool holds (VIMU_FIRMWARE_STREAM_POOL)";
  for (const AxisErrors& axis : errors.axes) {
    std::size_t markov = 0;
    for (const GaussMarkovTerm& term : axis.bias_instability) markov += is_active(term) ? 1U : 0U;
    if (markov > kActiveMarkovPerAxis)
      return "more Gauss-Markov terms on one axis than this build holds (VIMU_FIRMWARE_ACTIVE_MARKOV_PER_AXIS)";
  }
  for (const AxisErrors& axis : errors.axes) {
    if (negative(axis.white_noise_density) || negative(axis.bias_random_walk_density) || negative(axis.turn_on_bias_sigma) ||
        negative(axis.quantization_noise)) {
      return "noise parameters must not be negative";
    }
    for (const GaussMarkovTerm& term : axis.bias_instability) {
      if (negative(term.sigma) || negative(term.correlation_time_s)) return "noise parameters must not be negative";
    }
    for (const SinusoidTerm& term : axis.sinusoids) {
      if (negative(term.amplitude) || negative(term.frequency_hz)) return "noise parameters must not be negative";
      // f < rate / 2: the sampled sine would alias otherwise.
      if (term.amplitude.raw() != 0 && 2 * static_cast<Int128>(term.frequency_hz.raw()) >= Int128{rate_hz} << 32) {
        return "a sinusoid's frequency must be below half the output rate";
      }
    }
    for (const OscillationTerm& term : axis.oscillations) {
      if (negative(term.sigma) || negative(term.frequency_hz) || negative(term.correlation_time_s)) {
        return "noise parameters must not be negative";
      }
      if (term.sigma.raw() != 0 && term.correlation_time_s.raw() == 0) return "an oscillation needs a correlation time";
      if (term.sigma.raw() != 0 && 2 * static_cast<Int128>(term.frequency_hz.raw()) >= Int128{rate_hz} << 32) {
        return "an oscillation's frequency must be below half the output rate";
      }
    }
    if (axis.white_filter_samples < 1 || axis.white_filter_samples > kMaxOutputFilterSamples) {
      return "the output filter takes 1 to 4 samples";
    }
  }
  if (negative(errors.output_lsb)) return "noise parameters must not be negative";
  return nullptr;
}

void SensorErrorModel::configure(const SensorErrors& errors, std::uint32_t enabled_terms, std::uint32_t rate_hz, const Xoshiro256& seeded,
                                 std::size_t sensor) {
  enabled_ = enabled_terms;
  rate_hz_ = rate_hz == 0 ? 1 : rate_hz;
  assign_streams(errors, seeded, sensor);
  const Q32 sqrt_rate = Q32::from_raw(static_cast<std::int64_t>(isqrt(static_cast<UInt128>(rate_hz_) << 64)));
  bias_ = SensorBiasState{};
  state_ = {};
  // The arithmetic first, the draws after (each from its own stream, so the order between
  // streams is free), and the matrices in a third function: each its own stack frame, so that
  // the draws' deep calls (the Gaussian tail) do not sit on the others' (a microcontroller's
  // stack bound is the sum along the deepest path).
  for (std::size_t axis = 0; axis < 3; ++axis) discretize(axis, errors.axes[axis], sqrt_rate);
  for (std::size_t axis = 0; axis < 3; ++axis) start_processes(axis, errors.axes[axis]);
  configure_matrices(errors);
}

// Every id in order, keeping this sensor's used slots (one pass: kStreamIds jumps). invalid()
// has checked that they fit the pool.
void SensorErrorModel::assign_streams(const SensorErrors& errors, const Xoshiro256& seeded, std::size_t sensor) {
  Xoshiro256 generator = seeded;
  pool_index_ = {};
  std::size_t pooled = 0;
  for (std::size_t id = 0; id < kStreamIds; ++id) {
    generator.jump();
    for (std::size_t axis = 0; axis < 3; ++axis) {
      for (std::size_t slot = 0; slot < kSlotsPerAxis; ++slot) {
        if (stream_id(sensor, axis, slot) != id || !draws_from(errors.axes[axis], enabled_, slot) || pooled == kStreamPool) {
          continue;
        }
        pool_index_[axis][slot] = static_cast<std::uint8_t>(pooled);
        streams_[pooled++] = generator;
      }
    }
  }
}

void SensorErrorModel::configure_matrices(const SensorErrors& errors) {
  for (std::size_t row = 0; row < 3; ++row) {
    for (std::size_t column = 0; column < 3; ++column) {
      matrix_[row][column] =
          row == column ? Q62::from_raw(static_cast<std::int64_t>(kOneQ62 + (Int128{errors.scale_factor_ppm[row]} << 62) / 1000000))
                        : errors.misalignment[row][column];
    }
  }
  g_sensitivity_ = errors.g_sensitivity;
  output_lsb_ = errors.output_lsb;
  lsb_divisor_ = UnsignedDivisor{static_cast<std::uint64_t>(output_lsb_.raw() > 0 ? output_lsb_.raw() : 1)};
}

// The per-sample factors of one axis's terms (no draws).
void SensorErrorModel::discretize(std::size_t axis, const AxisErrors& in, Q32 sqrt_rate) {
  AxisDiscrete& out = axes_[axis];
  out = AxisDiscrete{};
  out.white_sigma = multiply<32>(in.white_noise_density, sqrt_rate);
  out.filter_samples = in.white_filter_samples < 1 ? 1 : in.white_filter_samples;
  out.quantization_sigma = in.quantization_noise;
  out.walk_step_sigma = Q32::from_raw(saturate64((Int128{in.bias_random_walk_density.raw()} << 32) / sqrt_rate.raw()));
  for (std::size_t position = 0; position < kMaxGaussMarkovTerms; ++position) {
    const GaussMarkovTerm& term = in.bias_instability[position];
    if (!is_active(term) || out.markov_terms == kActiveMarkovPerAxis) continue;
    const std::size_t index = out.markov_terms++;
    const Q62 decay = decay_per_step(rate_hz_, term.correlation_time_s);
    out.markov_decay[index] = decay;
    out.markov_drive[index] = stationary_drive(decay);
    out.markov_sigma[index] = term.sigma;
    out.markov_slot[index] = static_cast<std::uint8_t>(position);
  }
  for (std::size_t position = 0; position < kMaxSinusoids; ++position) {
    const SinusoidTerm& term = in.sinusoids[position];
    if (term.amplitude.raw() == 0) continue;
    const std::size_t index = out.sinusoids++;
    out.sine_amplitude[index] = term.amplitude;
    out.sine_step[index] = static_cast<std::uint64_t>((static_cast<UInt128>(term.frequency_hz.raw()) << 32) / rate_hz_);
    out.sine_position[index] = static_cast<std::uint8_t>(position);
  }
  for (std::size_t position = 0; position < kMaxOscillations; ++position) {
    const OscillationTerm& term = in.oscillations[position];
    if (!is_active(term)) continue;
    const std::size_t index = out.oscillations++;
    const Q62 decay = decay_per_step(rate_hz_, term.correlation_time_s);
    const auto turn = static_cast<std::uint32_t>((static_cast<UInt128>(term.frequency_hz.raw()) << 32) / rate_hz_ >> 32);
    const SinCos rotation = sin_cos(BinaryAngle{turn});
    out.oscillation_cos[index] = Q62::from_raw(static_cast<std::int64_t>(round_shift(Int128{decay.raw()} * rotation.cos.raw(), 62)));
    out.oscillation_sin[index] = Q62::from_raw(static_cast<std::int64_t>(round_shift(Int128{decay.raw()} * rotation.sin.raw(), 62)));
    out.oscillation_drive[index] = stationary_drive(decay);
    out.oscillation_sigma[index] = term.sigma;
    out.oscillation_slot[index] = static_cast<std::uint8_t>(position);
  }
  out.bias_per_degc = in.bias_per_degc;
}

// Each process of one axis started in its stationary distribution (so the first hour is no
// different), the output filter full, the turn-on bias drawn.
void SensorErrorModel::start_processes(std::size_t axis, const AxisErrors& in) {
  const AxisDiscrete& out = axes_[axis];
  if ((enabled_ & kBiasInstability) != 0) {
    for (std::size_t index = 0; index < out.markov_terms; ++index) {
      const std::size_t position = out.markov_slot[index];
      const std::int64_t unit = unit_draw_q59(stream(axis, NoiseSlot::GaussMarkov0, position));
      state_[axis].markov_unit_q59[index] = unit;
      bias_.instability[axis][position] =
          Q32::from_raw(saturate64(round_shift(Int128{out.markov_sigma[index].raw()} * unit, kUnitFraction)));
    }
  }
  if ((enabled_ & kSinusoids) != 0) {
    for (std::size_t index = 0; index < out.sinusoids; ++index) {
      state_[axis].sine_phase[index] = slot_stream(axis, sinusoid_slot(out.sine_position[index])).next();
    }
  }
  if ((enabled_ & kOscillations) != 0) {
    for (std::size_t index = 0; index < out.oscillations; ++index) {
      Xoshiro256& rng = stream(axis, NoiseSlot::Oscillation0, out.oscillation_slot[index]);
      state_[axis].oscillation_unit_q59[index][0] = unit_draw_q59(rng);
      state_[axis].oscillation_unit_q59[index][1] = unit_draw_q59(rng);
    }
  }
  if ((enabled_ & kQuantizationNoise) != 0 && out.quantization_sigma.raw() != 0) {
    state_[axis].quantization_previous = draw(stream(axis, NoiseSlot::Quantization), out.quantization_sigma);
  }
  if ((enabled_ & kWhiteNoise) != 0) {
    // The filter starts full (as a running sensor's would be).
    for (std::size_t k = 1; k < out.filter_samples; ++k) {
      state_[axis].white_history[k] = draw(stream(axis, NoiseSlot::White), out.white_sigma);
    }
  }
  if ((enabled_ & kTurnOnBias) != 0) {
    bias_.turn_on[axis] = in.turn_on_bias_offset + draw(stream(axis, NoiseSlot::TurnOn), in.turn_on_bias_sigma);
  }
}

// The oscillations' sum at this sample, each state then turned and decayed by one step.
Q32 SensorErrorModel::oscillation_sample(std::size_t axis) {
  Q32 total{};
  for (std::size_t term = 0; term < axes_[axis].oscillations; ++term) {
    Xoshiro256& rng = stream(axis, NoiseSlot::Oscillation0, axes_[axis].oscillation_slot[term]);
    const Q32 w_re = standard_normal(rng);
    const Q32 w_im = standard_normal(rng);
    total += oscillation_step(axis, term, w_re, w_im);
  }
  return total;
}

// One step of an oscillation's complex state given its two drive draws; its output sigma Re z.
Q32 SensorErrorModel::oscillation_step(std::size_t axis, std::size_t term, Q32 drive_re, Q32 drive_im) {
  const AxisDiscrete& discrete = axes_[axis];
  std::array<std::int64_t, 2>& unit = state_[axis].oscillation_unit_q59[term];
  const Int128 c = discrete.oscillation_cos[term].raw(), s = discrete.oscillation_sin[term].raw();
  const Int128 drive = discrete.oscillation_drive[term].raw();
  const Int128 w_re = drive_re.raw(), w_im = drive_im.raw();
  const Int128 re = round_shift(c * unit[0] - s * unit[1], 62) + round_shift(w_re * drive, 62 + 32 - kUnitFraction);
  const Int128 im = round_shift(s * unit[0] + c * unit[1], 62) + round_shift(w_im * drive, 62 + 32 - kUnitFraction);
  unit[0] = clamp_unit_q59(re);
  unit[1] = clamp_unit_q59(im);
  return Q32::from_raw(saturate64(round_shift(Int128{discrete.oscillation_sigma[term].raw()} * unit[0], kUnitFraction)));
}

// One white-noise sample: the draw itself, or the mean of the last L draws (the output filter).
Q32 SensorErrorModel::white_sample(std::size_t axis) {
  const AxisDiscrete& discrete = axes_[axis];
  const Q32 fresh = draw(stream(axis, NoiseSlot::White), discrete.white_sigma);
  if (discrete.filter_samples <= 1) return fresh;
  std::array<Q32, kMaxOutputFilterSamples>& history = state_[axis].white_history;
  for (std::size_t k = discrete.filter_samples - 1; k > 0; --k) history[k] = history[k - 1];
  history[0] = fresh;
  Int128 sum = 0;
  for (std::size_t k = 0; k < discrete.filter_samples; ++k) sum += history[k].raw();
  return Q32::from_raw(saturate64(divide_rounding_away(sum, kFilterDivisors[discrete.filter_samples])));
}

std::array<Q32, 3> SensorErrorModel::apply(const std::array<Q32, 3>& truth, const std::array<Q32, 3>& specific_force,
                                           Q32 temperature_offset_degc) {
  // In parts, each its own frame: the draws' deep calls (the Gaussian tail) then sit on a
  // small stack (a microcontroller's bound is the sum along the deepest path).
  std::array<Q32, 3> measured = apply_matrices(truth, specific_force);
  VIMU_UNROLL_AXES_ON_PC
  for (std::size_t axis = 0; axis < 3; ++axis) measured[axis] = apply_axis(axis, measured[axis], temperature_offset_degc);
  return measured;
}

// Scale factor, misalignment and g-sensitivity: the matrices, no draws. Zero entries (most of a
// misalignment or g-sensitivity matrix) are skipped: a 128-bit product costs a 32-bit core tens of
// instructions, and adding an exact zero changes nothing.
std::array<Q32, 3> SensorErrorModel::apply_matrices(const std::array<Q32, 3>& truth, const std::array<Q32, 3>& specific_force) const {
  std::array<Q32, 3> measured = truth;
  if ((enabled_ & kScaleMisalignment) != 0) {
    for (std::size_t row = 0; row < 3; ++row) {
      Int128 sum = 0;
      for (std::size_t column = 0; column < 3; ++column) {
        if (matrix_[row][column].raw() != 0) sum += Int128{matrix_[row][column].raw()} * truth[column].raw();
      }
      measured[row] = Q32::from_raw(saturate64(round_shift(sum, 62)));
    }
  }
  if ((enabled_ & kGSensitivity) != 0) {
    for (std::size_t row = 0; row < 3; ++row) {
      Int128 sum = 0;
      for (std::size_t column = 0; column < 3; ++column) {
        if (g_sensitivity_[row][column].raw() != 0) sum += Int128{g_sensitivity_[row][column].raw()} * specific_force[column].raw();
      }
      measured[row] += Q32::from_raw(saturate64(round_shift(sum, 62)));
    }
  }
  return measured;
}

// One axis's bias processes (stepped first, so the state reported with a sample is the one in
// it), periodic terms, noise and rounding, added to its value.
Q32 SensorErrorModel::apply_axis(std::size_t axis, Q32 value, Q32 temperature_offset_degc) {
  AxisDiscrete& discrete = axes_[axis];
  AxisState& state = state_[axis];
  Q32 measured = value;
  Q32 bias{};
  if ((enabled_ & kTurnOnBias) != 0) bias += bias_.turn_on[axis];
  if ((enabled_ & kBiasRandomWalk) != 0) {
    bias_.random_walk[axis] += draw(stream(axis, NoiseSlot::RandomWalk), discrete.walk_step_sigma);
    bias += bias_.random_walk[axis];
  }
  if ((enabled_ & kBiasInstability) != 0) {
    for (std::size_t term = 0; term < discrete.markov_terms; ++term) {
      const std::size_t position = discrete.markov_slot[term];
      const Q32 drive = standard_normal(stream(axis, NoiseSlot::GaussMarkov0, position));
      const Q32 value_of_term = markov_step(axis, term, drive);
      bias_.instability[axis][position] = value_of_term;
      bias += value_of_term;
    }
  }
  if ((enabled_ & kTemperatureBias) != 0) bias += multiply<32>(discrete.bias_per_degc, temperature_offset_degc);
  bias_.total[axis] = bias;
  measured += bias;
  if ((enabled_ & kSinusoids) != 0) measured += sinusoid_sample(axis);
  if ((enabled_ & kOscillations) != 0) measured += oscillation_sample(axis);
  if ((enabled_ & kWhiteNoise) != 0) measured += white_sample(axis);
  if ((enabled_ & kQuantizationNoise) != 0 && discrete.quantization_sigma.raw() != 0) {
    const Q32 error = draw(stream(axis, NoiseSlot::Quantization), discrete.quantization_sigma);
    measured += Q32::from_raw(saturate64((Int128{error.raw()} - state.quantization_previous.raw()) * rate_hz_));
    state.quantization_previous = error;
  }
  if ((enabled_ & kQuantization) != 0 && output_lsb_.raw() > 0) {
    // To the nearest multiple of the LSB, ties away from zero.
    const Int128 steps = divide_rounding_away(measured.raw(), lsb_divisor_);
    measured = Q32::from_raw(saturate64(steps * output_lsb_.raw()));
  }
  return measured;
}

// The sinusoids' sum at this sample, each phase then advanced by one step.
Q32 SensorErrorModel::sinusoid_sample(std::size_t axis) {
  const AxisDiscrete& discrete = axes_[axis];
  AxisState& state = state_[axis];
  Q32 total{};
  for (std::size_t term = 0; term < discrete.sinusoids; ++term) {
    const SinCos sine = sin_cos(BinaryAngle{static_cast<std::uint32_t>(state.sine_phase[term] >> 32U)});
    total += multiply<32>(discrete.sine_amplitude[term], sine.sin);
    state.sine_phase[term] += discrete.sine_step[term];
  }
  return total;
}

// One Gauss-Markov step of a unit state, given its drive draw: z = phi z + sqrt(1 - phi^2) w.
Q32 SensorErrorModel::markov_step(std::size_t axis, std::size_t term, Q32 drive_draw) {
  const AxisDiscrete& discrete = axes_[axis];
  std::int64_t& unit = state_[axis].markov_unit_q59[term];
  const Int128 next = round_shift(Int128{unit} * discrete.markov_decay[term].raw(), 62) +
                      round_shift(Int128{drive_draw.raw()} * discrete.markov_drive[term].raw(), 62 + 32 - kUnitFraction);
  unit = clamp_unit_q59(next);
  return Q32::from_raw(saturate64(round_shift(wide_product(discrete.markov_sigma[term].raw(), unit), kUnitFraction)));
}

}  // namespace vimu::firmware
