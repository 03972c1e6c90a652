#include "vimu/firmware/errors/error_model.hpp"

#include <cstdint>
#include <tuple>
#include <type_traits>

#include "terms/bias_random_walk.hpp"
#include "terms/gauss_markov.hpp"
#include "terms/oscillations.hpp"
#include "terms/quantization_noise.hpp"
#include "terms/second_order_nonlinearity.hpp"
#include "terms/sinusoids.hpp"
#include "terms/temperature_bias.hpp"
#include "terms/turn_on_bias.hpp"
#include "terms/white_noise.hpp"

namespace vimu::firmware {
namespace {

// Calls visit(std::type_identity<Data>{}) for each term's per-axis struct, in AxisTermData's
// order: the static dispatch over the terms (Data::Term is the term's code).
template <typename Visit>
constexpr void for_each_term(Visit&& visit) {
  [&]<typename... Data>(std::type_identity<std::tuple<Data...>>) {
    (visit(std::type_identity<Data>{}), ...);
  }(std::type_identity<AxisTermData>{});
}

}  // namespace

bool SensorErrorModel::draws_from(const AxisErrors& axis, std::uint32_t enabled_terms, std::size_t slot) {
  bool draws = false;
  for_each_term([&](auto data) {
    using Term = typename decltype(data)::type::Term;
    draws = draws || ((enabled_terms & Term::kSwitch) != 0 && Term::draws_from(axis, slot));
  });
  return draws;
}

const char* SensorErrorModel::invalid(const SensorErrors& errors, std::uint32_t rate_hz, std::uint32_t enabled_terms) {
  std::size_t streams = 0;
  for (const AxisErrors& axis : errors.axes) {
    for (std::size_t slot = 0; slot < kSlotsPerAxis; ++slot) streams += draws_from(axis, enabled_terms, slot) ? 1U : 0U;
  }
  if (streams > kStreamPool) return "more random noise terms than this build's stream pool holds (VIMU_FIRMWARE_STREAM_POOL)";
  const char* problem = nullptr;
  for (const AxisErrors& axis : errors.axes) {
    for_each_term([&](auto data) {
      if (problem == nullptr) problem = decltype(data)::type::Term::invalid(axis, rate_hz);
    });
  }
  if (problem == nullptr && terms::negative(errors.output_lsb)) problem = terms::kNegative;
  return problem;
}

void SensorErrorModel::configure(const SensorErrors& errors, std::uint32_t enabled_terms, std::uint32_t rate_hz, const Xoshiro256& seeded,
                                 std::size_t sensor) {
  enabled_ = enabled_terms;
  rate_hz_ = rate_hz == 0 ? 1 : rate_hz;
  assign_streams(errors, seeded, sensor);
  const Q32 sqrt_rate = Q32::from_raw(static_cast<std::int64_t>(isqrt(static_cast<UInt128>(rate_hz_) << 64)));
  bias_ = SensorBiasState{};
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
          row == column ? Q62::from_raw(static_cast<std::int64_t>(terms::kOneQ62 + (Int128{errors.scale_factor_ppm[row]} << 62) / 1000000))
                        : errors.misalignment[row][column];
    }
  }
  g_sensitivity_ = errors.g_sensitivity;
  output_lsb_ = errors.output_lsb;
  lsb_divisor_ = UnsignedDivisor{static_cast<std::uint64_t>(output_lsb_.raw() > 0 ? output_lsb_.raw() : 1)};
}

// The per-sample factors of one axis's terms (no draws), their states reset.
void SensorErrorModel::discretize(std::size_t axis, const AxisErrors& in, Q32 sqrt_rate) {
  const terms::TermRate rate{rate_hz_, sqrt_rate};
  for_each_term([&](auto data) {
    using Data = typename decltype(data)::type;
    Data& of_term = std::get<Data>(axes_[axis]);
    of_term = Data{};  // term by term: a whole axis's temporary would sit on a microcontroller's stack
    Data::Term::discretize(in, rate, of_term);
  });
}

// Each process of one axis started in its stationary distribution, the output filter full, the
// turn-on bias drawn (each term that is on).
void SensorErrorModel::start_processes(std::size_t axis, const AxisErrors& in) {
  const terms::TermContext context{streams_.data(), pool_index_[axis].data(), bias_, axis, rate_hz_};
  for_each_term([&](auto data) {
    using Data = typename decltype(data)::type;
    if ((enabled_ & Data::Term::kSwitch) != 0) Data::Term::start(in, std::get<Data>(axes_[axis]), context);
  });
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

// One axis's bias terms (stepped first, so the state reported with a sample is the one in it),
// then the others, and the sensor's rounding, added to its value.
Q32 SensorErrorModel::apply_axis(std::size_t axis, Q32 value, Q32 temperature_offset_degc) {
  AxisTermData& terms_of_axis = axes_[axis];
  const terms::TermContext context{streams_.data(), pool_index_[axis].data(), bias_, axis, rate_hz_, temperature_offset_degc, value};
  auto step_part = [&](auto bias_part, Q32& sum) {  // bias_part: std::true_type or std::false_type
    for_each_term([&](auto data) {
      using Term = typename decltype(data)::type::Term;
      if constexpr (Term::kBias == decltype(bias_part)::value) {
        if ((enabled_ & Term::kSwitch) != 0) Term::step(std::get<typename decltype(data)::type>(terms_of_axis), context, sum);
      }
    });
  };
  Q32 bias{};
  step_part(std::true_type{}, bias);
  bias_.total[axis] = bias;
  Q32 measured = value;
  measured += bias;
  step_part(std::false_type{}, measured);
  if ((enabled_ & kQuantization) != 0 && output_lsb_.raw() > 0) {
    // To the nearest multiple of the LSB, ties away from zero.
    const Int128 steps = terms::divide_rounding_away(measured.raw(), lsb_divisor_);
    measured = Q32::from_raw(saturate64(steps * output_lsb_.raw()));
  }
  return measured;
}

}  // namespace vimu::firmware
