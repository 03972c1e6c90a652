#include "vimu/firmware/errors/error_model.hpp"

#include "vimu/firmware/math/exp_log.hpp"
#include "vimu/firmware/math/gaussian.hpp"

namespace vimu::firmware {
namespace {

constexpr std::int64_t kOneQ62 = std::int64_t{1} << 62;

Xoshiro256& stream(std::array<std::array<Xoshiro256, kStreamsPerAxis>, 3>& streams, std::size_t axis, NoiseStream which,
                   std::size_t offset = 0) {
  return streams[axis][static_cast<std::size_t>(which) + offset];
}

Q32 draw(Xoshiro256& rng, Q32 sigma) { return multiply<32>(sigma, standard_normal(rng)); }

}  // namespace

void SensorErrorModel::configure(const SensorErrors& errors, std::uint32_t enabled_terms, std::uint32_t rate_hz,
                                 Xoshiro256& rng_base) {
  enabled_ = enabled_terms;
  for (auto& axis_streams : streams_) {
    for (auto& rng : axis_streams) {
      rng_base.jump();
      rng = rng_base;
    }
  }
  const Q32 sqrt_rate = Q32::from_raw(static_cast<std::int64_t>(isqrt(static_cast<UInt128>(rate_hz) << 64)));
  bias_ = SensorBiasState{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const AxisErrors& in = errors.axes[axis];
    AxisDiscrete& out = axes_[axis];
    out = AxisDiscrete{};
    out.white_sigma = multiply<32>(in.white_noise_density, sqrt_rate);
    out.walk_step_sigma = Q32::from_raw(saturate64((Int128{in.bias_random_walk_density.raw()} << 32) / sqrt_rate.raw()));
    for (const GaussMarkovTerm& term : in.bias_instability) {
      if (term.correlation_time_s.raw() <= 0 || term.sigma.raw() == 0) continue;
      const std::size_t index = out.markov_terms++;
      const Q62 decay = decay_per_step(rate_hz, term.correlation_time_s);
      const Int128 one_minus_decay_squared = Int128{kOneQ62} - ((Int128{decay.raw()} * decay.raw()) >> 62);
      const Q62 drive_fraction = Q62::from_raw(static_cast<std::int64_t>(isqrt(static_cast<UInt128>(one_minus_decay_squared) << 62)));
      out.markov_decay[index] = decay;
      out.markov_drive[index] = multiply<32>(term.sigma, drive_fraction);
      // Start each process in its stationary distribution, so the first hour is no different.
      if ((enabled_ & kBiasInstability) != 0) {
        bias_.instability[axis][index] = draw(stream(streams_, axis, NoiseStream::Instability0, index), term.sigma);
      }
    }
    out.bias_per_degc = in.bias_per_degc;
    if ((enabled_ & kTurnOnBias) != 0) {
      bias_.turn_on[axis] = in.turn_on_bias_offset + draw(stream(streams_, axis, NoiseStream::TurnOn), in.turn_on_bias_sigma);
    }
  }
  for (std::size_t row = 0; row < 3; ++row) {
    for (std::size_t column = 0; column < 3; ++column) {
      matrix_[row][column] = row == column
                                 ? Q62::from_raw(static_cast<std::int64_t>(
                                       kOneQ62 + (Int128{errors.scale_factor_ppm[row]} << 62) / 1000000))
                                 : errors.misalignment[row][column];
    }
  }
  g_sensitivity_ = errors.g_sensitivity;
}

std::array<Q32, 3> SensorErrorModel::apply(const std::array<Q32, 3>& truth, const std::array<Q32, 3>& specific_force,
                                           Q32 temperature_offset_degc) {
  std::array<Q32, 3> measured = truth;
  if ((enabled_ & kScaleMisalignment) != 0) {
    for (std::size_t row = 0; row < 3; ++row) {
      Int128 sum = 0;
      for (std::size_t column = 0; column < 3; ++column) sum += Int128{matrix_[row][column].raw()} * truth[column].raw();
      measured[row] = Q32::from_raw(saturate64(round_shift(sum, 62)));
    }
  }
  if ((enabled_ & kGSensitivity) != 0) {
    for (std::size_t row = 0; row < 3; ++row) {
      Int128 sum = 0;
      for (std::size_t column = 0; column < 3; ++column) {
        sum += Int128{g_sensitivity_[row][column].raw()} * specific_force[column].raw();
      }
      measured[row] += Q32::from_raw(saturate64(round_shift(sum, 62)));
    }
  }
  for (std::size_t axis = 0; axis < 3; ++axis) {
    AxisDiscrete& discrete = axes_[axis];
    Q32 bias{};
    if ((enabled_ & kTurnOnBias) != 0) bias += bias_.turn_on[axis];
    // Processes step first, so the state reported with a sample is the one in it.
    if ((enabled_ & kBiasRandomWalk) != 0) {
      bias_.random_walk[axis] += draw(stream(streams_, axis, NoiseStream::RandomWalk), discrete.walk_step_sigma);
      bias += bias_.random_walk[axis];
    }
    if ((enabled_ & kBiasInstability) != 0) {
      for (std::size_t term = 0; term < discrete.markov_terms; ++term) {
        Q32& state = bias_.instability[axis][term];
        state = multiply<32>(state, discrete.markov_decay[term]) +
                draw(stream(streams_, axis, NoiseStream::Instability0, term), discrete.markov_drive[term]);
        bias += state;
      }
    }
    if ((enabled_ & kTemperatureBias) != 0) bias += multiply<32>(discrete.bias_per_degc, temperature_offset_degc);
    bias_.total[axis] = bias;
    measured[axis] += bias;
    if ((enabled_ & kWhiteNoise) != 0) measured[axis] += draw(stream(streams_, axis, NoiseStream::White), discrete.white_sigma);
  }
  return measured;
}

}  // namespace vimu::firmware
