// The Cortex-M image's configuration of the core, on x86: the portable 128-bit type, 12 random
// streams per sensor and 2 Gauss-Markov terms per axis (firmware/CMakeLists.txt). Configurations
// beyond those capacities are refused with the reason; those within run.
#include <gtest/gtest.h>

#include <string_view>

#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/firmware/math/gaussian.hpp"

namespace vimu::firmware {
namespace {

static_assert(!kNativeInt128 && kStreamPool == 12 && kActiveMarkovPerAxis == 2 && !kClassicCan && !kTruthPose,
              "built with the MCU capacities");

// The course profile as the boards configure it: the serial stream, no truth pose.
ImuConfig course() {
  ImuConfig config = config_from_profile(*find_profile("course"));
  config.encoding = Encoding::Serial;
  config.truth_pose = false;
  return config;
}

TEST(PortableCapacity, TheProfilesAndOneMarkovTermPerAxisFit) {
  ImuConfig config = course();
  for (auto& axis : config.gyro.axes) axis.bias_instability[0] = {Q32::from_ratio(1, 10000), Q32::from_int(100)};
  ImuEmulator imu;
  EXPECT_EQ(imu.configure(config), ConfigError::None) << imu.error_detail();
  StepOutput out;
  EXPECT_EQ(imu.step(out), StepResult::Ok);
}

TEST(PortableCapacity, ThreeMarkovTermsOnAnAxisAreRefused) {
  ImuConfig config = course();
  for (std::size_t k = 0; k < 3; ++k) config.accel.axes[1].bias_instability[k] = {Q32::from_ratio(1, 10000), Q32::from_int(50)};
  ImuEmulator imu;
  EXPECT_EQ(imu.configure(config), ConfigError::BadErrorModel);
  EXPECT_NE(std::string_view(imu.error_detail()).find("VIMU_FIRMWARE_ACTIVE_MARKOV_PER_AXIS"), std::string_view::npos);
}

TEST(PortableCapacity, MoreStreamsThanThePoolAreRefused) {
  ImuConfig config = course();  // white, walk, turn-on: 9 streams; two Gauss-Markov terms per axis: 15
  for (auto& axis : config.gyro.axes) {
    axis.bias_instability[0] = {Q32::from_ratio(1, 10000), Q32::from_int(100)};
    axis.bias_instability[1] = {Q32::from_ratio(1, 10000), Q32::from_int(10)};
  }
  ImuEmulator imu;
  EXPECT_EQ(imu.configure(config), ConfigError::BadErrorModel);
  EXPECT_NE(std::string_view(imu.error_detail()).find("VIMU_FIRMWARE_STREAM_POOL"), std::string_view::npos);
}

TEST(PortableCapacity, ClassicFramingAndTheTruthPoseAreRefusedWithTheReason) {
  ImuConfig config = course();
  config.encoding = Encoding::Classic;
  ImuEmulator imu;
  EXPECT_EQ(imu.configure(config), ConfigError::NotInThisBuild);
  EXPECT_NE(std::string_view(imu.error_detail()).find("VIMU_FIRMWARE_CLASSIC_CAN"), std::string_view::npos);
  config = course();
  config.truth_pose = true;
  EXPECT_EQ(imu.configure(config), ConfigError::NotInThisBuild);
  EXPECT_NE(std::string_view(imu.error_detail()).find("VIMU_FIRMWARE_TRUTH_POSE"), std::string_view::npos);
  config.encoding = Encoding::Fd;  // CAN FD without the pose: built
  config.truth_pose = false;
  EXPECT_EQ(imu.configure(config), ConfigError::None) << imu.error_detail();
  config.motion = MotionKind::Course;
  EXPECT_EQ(imu.configure(config), ConfigError::None) << imu.error_detail();
  StepOutput out;
  EXPECT_EQ(imu.step(out), StepResult::Ok);
  EXPECT_FALSE(out.truth.has_pose);
  EXPECT_EQ(out.frame_count, 2U);  // INFO and the sample, CAN FD
}

}  // namespace
}  // namespace vimu::firmware

namespace vimu::firmware {
namespace {

// The compact ziggurat tables keep the fast-accept bound's top 32 bits; where a mantissa shares
// them, the bound is computed. Checked around every layer's bound, against the bound computed
// here from the edges with __int128 (x86 has it, whatever the firmware's type).
TEST(PortableCapacity, TheCompactFastAcceptDecidesAsTheFullBound) {
  static_assert(ziggurat::kCompactTables);
  for (std::size_t layer = 0; layer < static_cast<std::size_t>(ziggurat::kLayers); ++layer) {
    __extension__ typedef unsigned __int128 U128;
    const auto bound = static_cast<std::uint64_t>((static_cast<U128>(ziggurat::kTables.x_q62[layer + 1]) << ziggurat::kMantissaBits) /
                                                  ziggurat::kTables.x_q62[layer]);
    const std::uint64_t block = bound & ~((std::uint64_t{1} << 23U) - 1U);  // the first mantissa with the same top bits
    for (const std::uint64_t mantissa : {bound - 1, bound, bound + 1, block, block - 1, block + (std::uint64_t{1} << 23U), std::uint64_t{0},
                                         (std::uint64_t{1} << ziggurat::kMantissaBits) - 1}) {
      if (mantissa >= (std::uint64_t{1} << ziggurat::kMantissaBits)) continue;
      ASSERT_EQ(ziggurat::below_inner_ratio(layer, mantissa), mantissa < bound) << layer << " " << mantissa;
    }
  }
}

}  // namespace
}  // namespace vimu::firmware
