#include "vimu/firmware/imu_emulator.hpp"

#include "vimu/firmware/math/exp_log.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::firmware {
namespace {

constexpr std::int64_t kNanosecondsPerSecond = 1000000000;

Q32 gyro_full_scale_rad_s(std::uint16_t dps) { return multiply<32>(Q32::from_int(dps), Q62::from_raw(kDegreeQ62)); }
Q32 accel_full_scale_m_s2(std::uint8_t g) { return Q32::from_ratio(std::int64_t{g} * 980665, 100000); }

void copy_noise(const NoiseSpec& spec, SensorErrors& errors) {
  for (AxisErrors& axis : errors.axes) {
    axis.white_noise_density = spec.white_noise_density;
    axis.bias_random_walk_density = spec.bias_random_walk_density;
    axis.bias_instability[0] = {spec.bias_instability_sigma, spec.bias_instability_time_s};
    axis.turn_on_bias_sigma = spec.turn_on_bias_sigma;
  }
}

class Fnv1a32 {
 public:
  void add(std::uint64_t value, unsigned bytes) {
    for (unsigned i = 0; i < bytes; ++i) {
      hash_ ^= static_cast<std::uint8_t>(value >> (8U * i));
      hash_ *= 16777619U;
    }
  }
  void add(Q32 value) { add(static_cast<std::uint64_t>(value.raw()), 8); }
  void add(Q62 value) { add(static_cast<std::uint64_t>(value.raw()), 8); }
  void add(const SensorErrors& errors) {
    for (const AxisErrors& axis : errors.axes) {
      add(axis.white_noise_density);
      add(axis.bias_random_walk_density);
      for (const GaussMarkovTerm& term : axis.bias_instability) {
        add(term.sigma);
        add(term.correlation_time_s);
      }
      add(axis.turn_on_bias_sigma);
      add(axis.turn_on_bias_offset);
      add(axis.bias_per_degc);
      add(axis.white_filter_samples, 1);
      add(axis.quantization_noise);
      for (std::size_t k = 0; k < 2; ++k) {
        add(axis.sinusoids[k].amplitude);
        add(axis.sinusoids[k].frequency_hz);
      }
      for (const OscillationTerm& term : axis.oscillations) {
        add(term.sigma);
        add(term.frequency_hz);
        add(term.correlation_time_s);
      }
      // Sinusoids 2 and up came later: hashed only when set, so every earlier configuration
      // keeps its hash.
      for (std::size_t k = 2; k < kMaxSinusoids; ++k) {
        if (axis.sinusoids[k].amplitude.raw() == 0) continue;
        add(k, 1);
        add(axis.sinusoids[k].amplitude);
        add(axis.sinusoids[k].frequency_hz);
      }
      for (const AxisScalarField& scalar : kAxisScalarFields) {
        if (scalar.hashed_when_set && (axis.*scalar.field).raw() != 0) {
          add(static_cast<std::uint8_t>(scalar.term), 1);
          add(axis.*scalar.field);
        }
      }
    }
    add(errors.output_lsb);
    for (std::int32_t ppm : errors.scale_factor_ppm) add(static_cast<std::uint32_t>(ppm), 4);
    for (const auto& row : errors.misalignment) {
      for (Q62 value : row) add(value);
    }
    for (const auto& row : errors.g_sensitivity) {
      for (Q62 value : row) add(value);
    }
  }
  std::uint32_t value() const { return hash_; }

 private:
  std::uint32_t hash_ = 2166136261U;
};

}  // namespace

ImuConfig config_from_profile(const DeviceProfile& profile) {
  ImuConfig config;
  config.profile_id = profile.id;
  config.rate_hz = profile.output_rate_hz;
  config.gyro_full_scale_dps = profile.gyro_full_scale_dps;
  config.accel_full_scale_g = profile.accel_full_scale_g;
  config.gravity_m_s2 = profile.world_gravity_m_s2;
  copy_noise(profile.gyro, config.gyro);
  copy_noise(profile.accel, config.accel);
  return config;
}

const char* describe(ConfigError error) {
  switch (error) {
    case ConfigError::None:
      return "ok";
    case ConfigError::ZeroRate:
      return "the output rate must be at least 1 Hz";
    case ConfigError::ZeroRange:
      return "full-scale ranges must be non-zero";
    case ConfigError::BadNode:
      return "node must be 0..15";
    case ConfigError::BadBusBase:
      return "bus base must be a multiple of 16 no larger than 0x6F0";
    case ConfigError::BadErrorModel:
      return "the error model cannot be emulated (ImuEmulator::error_detail() says why)";
    case ConfigError::NotInThisBuild:
      return "this build leaves out what the configuration asks for (ImuEmulator::error_detail() says what)";
  }
  return "unknown configuration error";
}

namespace {

// The switch of each kAxisScalarFields row, at compile time (the image holds no term table).
constexpr auto kScalarFieldSwitches = [] {
  std::array<std::uint32_t, kAxisScalarFields.size()> switches{};
  for (std::size_t i = 0; i < switches.size(); ++i) switches[i] = protocol::switch_mask(kAxisScalarFields[i].term);
  return switches;
}();

// The switches of the terms added after the hash was fixed (AxisScalarField::hashed_when_set)
// whose value is set on some axis.
std::uint32_t later_switches_in_use(const ImuConfig& config) {
  std::uint32_t switches = 0;
  for (std::size_t i = 0; i < kAxisScalarFields.size(); ++i) {
    for (const SensorErrors* errors : {&config.gyro, &config.accel}) {
      for (const AxisErrors& axis : errors->axes) {
        if (kAxisScalarFields[i].hashed_when_set && (axis.*kAxisScalarFields[i].field).raw() != 0) switches |= kScalarFieldSwitches[i];
      }
    }
  }
  return switches;
}

}  // namespace

std::uint32_t config_hash(const ImuConfig& config) {
  Fnv1a32 hash;
  hash.add(config.profile_id, 1);
  hash.add(config.rate_hz, 2);
  hash.add(config.gyro_full_scale_dps, 2);
  hash.add(config.accel_full_scale_g, 1);
  hash.add(config.node, 1);
  hash.add(config.bus_base, 2);
  hash.add(static_cast<std::uint8_t>(config.encoding), 1);
  hash.add(config.seed, 8);
  hash.add(config.enabled_terms & kSwitchesAlwaysHashed, 4);
  hash.add(config.gyro);
  hash.add(config.accel);
  hash.add(static_cast<std::uint8_t>(config.motion), 1);
  hash.add(config.attitude.roll_rad);
  hash.add(config.attitude.pitch_rad);
  hash.add(config.attitude.yaw_rad);
  hash.add(config.gravity_m_s2);
  hash.add(static_cast<std::uint8_t>(config.underrun), 1);
  hash.add(config.temperature.start_degc);
  hash.add(config.temperature.final_degc);
  hash.add(config.temperature.time_constant_s);
  hash.add(config.temperature.reference_degc);
  hash.add(config.clock_drift_ppm);
  hash.add(static_cast<std::uint64_t>(config.sensor_time_offset_ns), 8);
  if (const std::uint32_t later = later_switches_in_use(config); later != 0) hash.add(config.enabled_terms & later, 4);
  return hash.value();
}

ConfigError ImuEmulator::configure(const ImuConfig& config) {
  const ConfigError result = check(config);
  if (result != ConfigError::None) return result;
  config_ = RunConfig{config.rate_hz,   config.node,          config.bus_base,
                      config.encoding,  config.enabled_terms, config.motion,
                      config.underrun,  config.temperature,   config.sensor_time_offset_ns,
                      config.truth_pose};
  rate_divisor_ = UnsignedDivisor{config.rate_hz};
  const Xoshiro256 seeded(config.seed);
  gyro_errors_.configure(config.gyro, config.enabled_terms, config.rate_hz, seeded, 0);
  accel_errors_.configure(config.accel, config.enabled_terms & ~static_cast<std::uint32_t>(kGSensitivity), config.rate_hz, seeded, 1);
  configure_output_stage(config);
  configure_motion(config);
  return ConfigError::None;
}

void ImuEmulator::configure_motion(const ImuConfig& config) {
  static_motion_.set(config.attitude, config.gravity_m_s2);
  last_truth_ = static_motion_.sample();
}

// The rest of configure(), in its own frame: not on the stack while the error models draw.
void ImuEmulator::configure_output_stage(const ImuConfig& config) {
  reduction_ = config.encoding != Encoding::Classic          ? Reduction::Full32
               : (config.enabled_terms & kQuantization) != 0 ? Reduction::Round16
                                                             : Reduction::CarryRound16;
  carried_ = {};
  gyro_inverse_full_scale_ = (Int128{1} << 95) / gyro_full_scale_rad_s(config.gyro_full_scale_dps).raw();
  accel_inverse_full_scale_ = (Int128{1} << 95) / accel_full_scale_m_s2(config.accel_full_scale_g).raw();
  const TemperatureProfile& temperature = config.temperature;
  temperature_deviation_ = temperature.time_constant_s.raw() > 0 ? temperature.start_degc - temperature.final_degc : Q32{};
  temperature_decay_ = decay_per_step(config.rate_hz, temperature.time_constant_s);
  // ppm (Q32) as a Q62 fraction: ppm * 2^30 / 10^6.
  clock_drift_fraction_ = Q62::from_raw(saturate64((Int128{config.clock_drift_ppm.raw()} << 30) / 1000000));
  info_ = device_info(config.profile_id, config.rate_hz, config.gyro_full_scale_dps, config.accel_full_scale_g, config_hash(config));
  stopped_ = false;
  sample_index_ = 0;
  feed_underruns_ = 0;
  info_counter_ = 0;
}

ConfigError ImuEmulator::check(const ImuConfig& config) {
  ConfigError result = ConfigError::None;
  if (config.rate_hz == 0)
    result = ConfigError::ZeroRate;
  else if (config.gyro_full_scale_dps == 0 || config.accel_full_scale_g == 0)
    result = ConfigError::ZeroRange;
  else if (config.node >= protocol::kMaxNodes)
    result = ConfigError::BadNode;
  else if (!protocol::is_valid_bus_base(config.bus_base))
    result = ConfigError::BadBusBase;
  error_detail_ = describe(result);
  if (result == ConfigError::None && !kClassicCan && config.encoding == Encoding::Classic) {
    result = ConfigError::NotInThisBuild;
    error_detail_ = "this build has no classic CAN framing (VIMU_FIRMWARE_CLASSIC_CAN=0): use CAN FD or serial";
  } else if (result == ConfigError::None && !kTruthPose && config.truth_pose) {
    result = ConfigError::NotInThisBuild;
    error_detail_ = "this build computes no truth pose (VIMU_FIRMWARE_TRUTH_POSE=0): set ImuConfig::truth_pose false";
  }
  for (const SensorErrors* errors : {&config.gyro, &config.accel}) {
    const char* problem = SensorErrorModel::invalid(*errors, config.rate_hz, config.enabled_terms);
    if (result == ConfigError::None && problem != nullptr) {
      result = ConfigError::BadErrorModel;
      error_detail_ = problem;
    }
  }
  return result;
}

std::int64_t ImuEmulator::true_time_ns(std::uint64_t sample_index) const {
  // Whole periods plus the exact remainder: k / rate s = (k div rate) s + (k mod rate) / rate s,
  // in 64-bit integers (no 128-bit division on the per-sample path).
  const std::uint64_t seconds = rate_divisor_.quotient(sample_index);
  const std::uint64_t remainder = sample_index - seconds * config_.rate_hz;
  const std::uint64_t fraction_ns = rate_divisor_.quotient(remainder * kNanosecondsPerSecond + config_.rate_hz / 2U);
  return static_cast<std::int64_t>(seconds * kNanosecondsPerSecond + fraction_ns);
}

std::int64_t ImuEmulator::sensor_time_ns(std::int64_t true_time) const {
  Int128 sensor = Int128{config_.sensor_time_offset_ns} + true_time;
  if ((config_.enabled_terms & kClockDrift) != 0) {
    sensor += round_shift(Int128{true_time} * clock_drift_fraction_.raw(), 62);  // true_time * ppm / 10^6
  }
  return saturate64(sensor);
}

// Into the caller's sample (no 144-byte temporary on the step's stack frame).
void ImuEmulator::truth_at(std::uint64_t index, const TruthSample* fed, bool& stop, TruthSample& truth) {
  const std::int64_t time_ns = true_time_ns(index);
  switch (config_.motion) {
    case MotionKind::Static:
      truth = static_motion_.sample();
      break;
    case MotionKind::Course:
      course_.at(time_ns, config_.truth_pose, truth);
      break;
    case MotionKind::Feed:
      if (fed != nullptr) {
        last_truth_ = *fed;
      } else {
        ++feed_underruns_;
        stop = config_.underrun == UnderrunPolicy::FlagAndStop;
      }
      last_truth_.time_ns = time_ns;
      truth = last_truth_;
      break;
  }
  truth.time_ns = time_ns;
}

std::int32_t ImuEmulator::to_output(Q32 value, const Int128& inverse_full_scale, Int128& carried, bool& saturated) const {
  Int128 fraction_q95 = Int128{value.raw()} * inverse_full_scale;
  const bool quantize16 = kClassicCan && reduction_ != Reduction::Full32;
  const Int128 limit = quantize16 ? Int128{INT16_MAX} : Int128{INT32_MAX};
  const bool carry = kClassicCan && reduction_ == Reduction::CarryRound16;
  if (carry) fraction_q95 += carried;
  Int128 rounded = round_shift(fraction_q95, quantize16 ? 80U : 64U);
  if (carry) carried = fraction_q95 - rounded * (Int128{1} << 80U);
  bool clamped = false;
  if (rounded > limit) {
    rounded = limit;
    clamped = true;
  } else if (rounded < -limit - 1) {
    rounded = -limit - 1;
    clamped = true;
  }
  if (clamped) carried = 0;  // a clamped value carries no error forward
  if (clamped && (config_.enabled_terms & kSaturation) != 0) saturated = true;
  const auto output = static_cast<std::int64_t>(rounded);
  return static_cast<std::int32_t>(quantize16 ? output * 65536 : output);
}

StepResult ImuEmulator::step(StepOutput& out, const TruthSample* fed) {
  if (stopped_) return StepResult::Stopped;
  bool stop = false;
  truth_at(sample_index_, fed, stop, out.truth);
  out.temperature_degc = config_.temperature.final_degc + temperature_deviation_;
  temperature_deviation_ = multiply<32>(temperature_deviation_, temperature_decay_);
  const Q32 temperature_offset = out.temperature_degc - config_.temperature.reference_degc;
  const std::array<Q32, 3> gyro = gyro_errors_.apply(out.truth.gyro_rad_s, out.truth.specific_force_m_s2, temperature_offset);
  const std::array<Q32, 3> accel = accel_errors_.apply(out.truth.specific_force_m_s2, out.truth.specific_force_m_s2, temperature_offset);
  out.gyro_bias = gyro_errors_.bias();
  out.accel_bias = accel_errors_.bias();

  protocol::SampleRecord& sample = out.sample;
  sample.counter = static_cast<std::uint32_t>(sample_index_);
  sample.sensor_time_ns = static_cast<std::uint64_t>(sensor_time_ns(out.truth.time_ns));
  bool gyro_saturated = false;
  bool accel_saturated = false;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    sample.gyro_fs_q31[axis] = to_output(gyro[axis], gyro_inverse_full_scale_, carried_[axis], gyro_saturated);
    sample.accel_fs_q31[axis] = to_output(accel[axis], accel_inverse_full_scale_, carried_[axis + 3], accel_saturated);
  }
  sample.status = static_cast<std::uint8_t>((gyro_saturated ? protocol::kStatusGyroSaturated : 0) |
                                            (accel_saturated ? protocol::kStatusAccelSaturated : 0) | (stop ? protocol::kStatusFault : 0) |
                                            (sync_in_pending_ ? protocol::kStatusSyncInSeen : 0));
  sync_in_pending_ = false;
  const Int128 temperature_q8 = round_shift(out.temperature_degc.raw(), 24);
  sample.temperature_degc_q8 = static_cast<std::int16_t>(temperature_q8 > INT16_MAX   ? INT16_MAX
                                                         : temperature_q8 < INT16_MIN ? INT16_MIN
                                                                                      : temperature_q8);
  emit_frames(out);
  ++sample_index_;
  if (stop) stopped_ = true;
  return StepResult::Ok;
}

void ImuEmulator::emit_frames(StepOutput& out) {
  out.frame_count = 0;
  out.serial_size = 0;
  out.info_sent = sample_index_ == rate_divisor_.quotient(sample_index_) * config_.rate_hz;
  const std::uint8_t node = config_.node;
  const std::uint16_t base = config_.bus_base;
  if (kClassicCan && config_.encoding == Encoding::Classic) {
    if (out.info_sent) {
      for (std::uint8_t page = 0; page < protocol::classic::kInfoPageCount; ++page) {
        protocol::classic::encode_info_page(info_, page, static_cast<std::uint8_t>(info_counter_++), base, node,
                                            out.frames[out.frame_count++]);
      }
    }
    protocol::classic::encode_sample(out.sample, base, node,
                                     std::span<protocol::CanFrame, protocol::classic::kFramesPerSample>(
                                         &out.frames[out.frame_count], protocol::classic::kFramesPerSample));
    out.frame_count += protocol::classic::kFramesPerSample;
    return;
  }
  if (out.info_sent) protocol::fd::encode_info(info_, info_counter_++, base, node, out.frames[out.frame_count++]);
  protocol::fd::encode_sample(out.sample, base, node, out.frames[out.frame_count++]);
  if (config_.encoding == Encoding::Serial) {
    for (std::size_t i = 0; i < out.frame_count; ++i) {
      out.serial_size +=
          protocol::serial::encode_packet(out.frames[i], &out.serial_bytes[out.serial_size], out.serial_bytes.size() - out.serial_size);
    }
  }
}

}  // namespace vimu::firmware
