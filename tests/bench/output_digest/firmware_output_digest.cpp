// A digest of everything the emulator emits (CAN frames, serial bytes, the truth with and
// without the pose, the reported biases) for every built-in profile x motion x encoding x
// {profile's errors, every error term} x {truth pose, none}, one line per configuration.
// tools/compare-output.sh compares two builds' lines: speed work must leave every line equal
// (the same frames, bit for bit).
// Usage: firmware_output_digest [STEPS]   (default 20000 samples per configuration)
#include <cstdio>
#include <cstdlib>

#include "vimu/boards/board_settings.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/firmware/profiles.hpp"

namespace {

using namespace vimu::firmware;

class Fnv1a64 {
 public:
  void add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) hash_ = (hash_ ^ bytes[i]) * 1099511628211ULL;
  }
  template <typename T>
  void add(const T& value) {
    add(&value, sizeof(value));
  }
  unsigned long long value() const { return hash_; }

 private:
  unsigned long long hash_ = 1469598103934665603ULL;
};

void add_step(const StepOutput& out, Fnv1a64& hash) {
  for (std::size_t f = 0; f < out.frame_count; ++f) {
    hash.add(out.frames[f].id);
    hash.add(out.frames[f].data.data(), out.frames[f].length);
  }
  hash.add(out.serial_bytes.data(), out.serial_size);
  hash.add(out.truth.time_ns);
  hash.add(out.truth.gyro_rad_s);
  hash.add(out.truth.specific_force_m_s2);
  if (out.truth.has_pose) {
    hash.add(out.truth.position_m);
    hash.add(out.truth.velocity_m_s);
    hash.add(out.truth.orientation_wxyz);
  }
  for (const SensorBiasState* bias : {&out.gyro_bias, &out.accel_bias}) {
    hash.add(bias->turn_on);
    hash.add(bias->random_walk);
    hash.add(bias->instability);
    hash.add(bias->total);
  }
  hash.add(out.temperature_degc);
}

}  // namespace

int main(int argc, char** argv) {
  const unsigned long steps = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 20000;
  constexpr Encoding kEncodings[] = {Encoding::Classic, Encoding::Fd, Encoding::Serial};
  unsigned seed = 1;
  for (const DeviceProfile& profile : kProfiles) {
    for (MotionKind motion : {MotionKind::Static, MotionKind::Course}) {
      for (Encoding encoding : kEncodings) {
        for (bool every_term : {false, true}) {
          for (bool pose : {false, true}) {
            ImuConfig config = config_from_profile(profile);
            config.motion = motion;
            config.encoding = encoding;
            if (every_term) vimu::boards::add_every_error_term(config);
            config.truth_pose = pose;
            config.seed = seed++;
            std::printf("%.*s motion=%d encoding=%d every_term=%d pose=%d ", static_cast<int>(profile.name.size()), profile.name.data(),
                        static_cast<int>(motion), static_cast<int>(encoding), every_term ? 1 : 0, pose ? 1 : 0);
            ImuEmulator imu;
            if (imu.configure(config) != ConfigError::None) {
              std::printf("refused: %s\n", imu.error_detail());
              continue;
            }
            static StepOutput out;
            Fnv1a64 hash;
            for (unsigned long k = 0; k < steps; ++k) {
              imu.step(out);
              add_step(out, hash);
            }
            std::printf("%016llx\n", hash.value());
          }
        }
      }
    }
  }
  return 0;
}
