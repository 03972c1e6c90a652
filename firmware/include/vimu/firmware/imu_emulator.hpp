#pragma once
// The emulated IMU: motion -> error model -> quantization and saturation -> wire frames.
// All state lives in the object (no globals, no heap); step() advances one sample and
// writes that sample's frames into the caller's StepOutput. Same seed and configuration,
// same bytes: on every run, optimization level and compiler.
#include <array>
#include <cstdint>

#include "vimu/firmware/build_options.hpp"
#include "vimu/firmware/errors/error_model.hpp"
#include "vimu/firmware/math/divide.hpp"
#include "vimu/firmware/math/random.hpp"
#include "vimu/firmware/motion/course_trajectory.hpp"
#include "vimu/firmware/motion/static_motion.hpp"
#include "vimu/firmware/motion/truth.hpp"
#include "vimu/firmware/profiles.hpp"
#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/ids.hpp"
#include "vimu/protocol/sample.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::firmware {

enum class Encoding : std::uint8_t { Classic, Fd, Serial };
// The CAN frames an encoding sends (serial: the FD frames, in COBS packets).
constexpr protocol::FrameFormat frame_format_of(Encoding encoding) {
  return encoding == Encoding::Classic ? protocol::FrameFormat::Classic : protocol::FrameFormat::Fd;
}
enum class MotionKind : std::uint8_t { Static, Course, Feed };
// What the IMU does when a truth feed has no sample for it.
enum class UnderrunPolicy : std::uint8_t {
  HoldLast,     // repeat the last truth (counted)
  FlagAndStop,  // emit one sample with the fault flag, then stop
};

struct TemperatureProfile {
  Q32 start_degc = Q32::from_int(25);
  Q32 final_degc = Q32::from_int(25);
  Q32 time_constant_s{};                   // exponential warm-up; 0 = constant at final
  Q32 reference_degc = Q32::from_int(25);  // bias temperature coefficients act on T - reference
};

struct ImuConfig {
  std::uint8_t profile_id = 0;
  std::uint16_t rate_hz = 200;
  std::uint16_t gyro_full_scale_dps = 2000;
  std::uint8_t accel_full_scale_g = 8;
  std::uint8_t node = 0;
  std::uint16_t bus_base = protocol::kDefaultBusBaseId;
  Encoding encoding = Encoding::Classic;
  std::uint64_t seed = 1;
  std::uint32_t enabled_terms = kAllErrorTerms;
  SensorErrors gyro{};
  SensorErrors accel{};
  MotionKind motion = MotionKind::Static;
  StaticAttitude attitude{};
  Q32 gravity_m_s2 = kCourseGravity_m_s2;
  UnderrunPolicy underrun = UnderrunPolicy::HoldLast;
  TemperatureProfile temperature{};
  Q32 clock_drift_ppm{};                   // sensor clock runs fast by this much (kClockDrift)
  std::int64_t sensor_time_offset_ns = 0;  // sensor clock at true time 0
  // Whether step() fills the truth's pose (position, velocity, orientation) on the course: what a
  // truth file needs. The wire carries none of it, so a board that writes no truth turns it off
  // (a fifth of the Cortex-M4's work per sample); the frames are the same either way, and
  // config_hash leaves it out.
  bool truth_pose = true;
};

// A configuration for `profile` with its noise on every axis and its default rate.
ImuConfig config_from_profile(const DeviceProfile& profile);

enum class ConfigError : std::uint8_t {
  None,
  ZeroRate,
  ZeroRange,
  BadNode,
  BadBusBase,
  BadErrorModel,   // negative noise, a sinusoid above Nyquist, a filter too long: error_detail()
  NotInThisBuild,  // classic CAN or the truth pose in a build without it: error_detail()
};
const char* describe(ConfigError error);

// Everything one step produces, in caller-owned memory.
struct StepOutput {
  static constexpr std::size_t kMaxFrames = protocol::classic::kInfoPageCount + protocol::classic::kFramesPerSample;
  protocol::SampleRecord sample{};
  TruthSample truth{};
  SensorBiasState gyro_bias{};
  SensorBiasState accel_bias{};
  Q32 temperature_degc{};
  std::array<protocol::CanFrame, kMaxFrames> frames{};
  std::size_t frame_count = 0;
  std::array<std::uint8_t, 2 * protocol::serial::kMaxWireBytes> serial_bytes{};
  std::size_t serial_size = 0;
  bool info_sent = false;
};

enum class StepResult : std::uint8_t { Ok, Stopped };

class ImuEmulator {
 public:
  ConfigError configure(const ImuConfig& config);
  // Advance one sample. For MotionKind::Feed, `fed` is the next truth sample or nullptr on
  // underrun; other motions ignore it.
  // Never inlined into the caller's loop: a microcontroller's stack bound is the sum of the
  // frames along the deepest path, and link-time optimization inlines across files.
  [[gnu::noinline]] StepResult step(StepOutput& out, const TruthSample* fed = nullptr);

  // A sync-in edge was seen (an interrupt on a real part): the next sample carries
  // protocol::kStatusSyncInSeen, once.
  void mark_sync_in() { sync_in_pending_ = true; }

  std::uint64_t samples() const { return sample_index_; }
  std::uint64_t feed_underruns() const { return feed_underruns_; }
  const protocol::DeviceInfo& info() const { return info_; }
  // What the last configure() found wrong, in words (for BadErrorModel: which rule the
  // error model broke); "ok" after success. A static string.
  const char* error_detail() const { return error_detail_; }
  std::int64_t true_time_ns(std::uint64_t sample_index) const;
  // The sensor clock reading (with drift) at a true time.
  std::int64_t sensor_time_ns(std::int64_t true_time_ns) const;

 private:
  VIMU_OWN_FRAME ConfigError check(const ImuConfig& config);
  VIMU_OWN_FRAME void configure_output_stage(const ImuConfig& config);
  VIMU_OWN_FRAME void configure_motion(const ImuConfig& config);
  VIMU_OWN_FRAME void truth_at(std::uint64_t index, const TruthSample* fed, bool& stop, TruthSample& truth);
  std::int32_t to_output(Q32 value, const Int128& inverse_full_scale, Int128& carried, bool& saturated) const;
  VIMU_OWN_FRAME void emit_frames(StepOutput& out);

  // What step() needs of the configuration: the error tables are kept only in their
  // discrete form (the error models), which is most of an ImuConfig and of a small part's RAM.
  struct RunConfig {
    std::uint16_t rate_hz = 200;
    std::uint8_t node = 0;
    std::uint16_t bus_base = protocol::kDefaultBusBaseId;
    Encoding encoding = Encoding::Classic;
    std::uint32_t enabled_terms = kAllErrorTerms;
    MotionKind motion = MotionKind::Static;
    UnderrunPolicy underrun = UnderrunPolicy::HoldLast;
    TemperatureProfile temperature{};
    std::int64_t sensor_time_offset_ns = 0;
    bool truth_pose = true;
  };
  RunConfig config_{};
  UnsignedDivisor rate_divisor_{RunConfig{}.rate_hz};  // by config_.rate_hz, without a divide call
  protocol::DeviceInfo info_{};
  SensorErrorModel gyro_errors_{};
  SensorErrorModel accel_errors_{};
  CourseTrajectory course_{};
  StaticMotion static_motion_{};
  // How values become wire values: the full 32 bits (CAN FD, serial); 16 bits rounded (classic
  // with the quantization term on: the sensor's own rounding); or 16 bits with the rounding
  // error carried to the next sample (classic with the term off: the wire must still round,
  // and first-order noise shaping keeps every running sum, i.e. integrated angle and
  // velocity, within half an LSB of the truth instead of drifting by a rounding bias).
  enum class Reduction : std::uint8_t { Full32, Round16, CarryRound16 };
  Reduction reduction_ = Reduction::Full32;
  std::array<Int128, 6> carried_{};     // CarryRound16: rounding error per axis (Q95 of full scale)
  Int128 gyro_inverse_full_scale_ = 0;  // 2^95 / full scale (Q32), so value * it >> 64 is Q31
  Int128 accel_inverse_full_scale_ = 0;
  Q62 temperature_decay_{};      // per-sample factor of the warm-up
  Q62 clock_drift_fraction_{};   // drift as a fraction (ppm * 1e-6)
  Q32 temperature_deviation_{};  // T - final
  TruthSample last_truth_{};
  bool stopped_ = false;
  bool sync_in_pending_ = false;
  std::uint64_t sample_index_ = 0;
  std::uint64_t feed_underruns_ = 0;
  std::uint32_t info_counter_ = 0;
  const char* error_detail_ = "ok";
};

// FNV-1a over the configuration's fields (what INFO announces as config_hash).
std::uint32_t config_hash(const ImuConfig& config);

}  // namespace vimu::firmware
