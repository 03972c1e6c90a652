// vimu::board_linux alone (this program links only it): the fault injector against a brute-force
// account of what each fault must do to the emulator's frames: which ticks lose or repeat their
// sample frame, which samples hold a value, exact counts, the same frames from the same seed,
// and a bad fault text refused by name.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "vimu/boards/linux/fault_injector.hpp"

namespace {

namespace board = vimu::boards::linux_board;
namespace firmware = vimu::firmware;
using vimu::protocol::FrameKind;

constexpr std::uint16_t kBusBase = 0x100;
constexpr std::uint8_t kNode = 2;

struct Tick {
  std::size_t sample_frames = 0;  // FD_SAMPLE frames sent this tick
  firmware::StepOutput out;
};

board::FaultCounts last_counts;  // of the last run

std::vector<Tick> run(const std::vector<std::string>& faults, std::size_t samples, std::uint64_t seed = 9) {
  firmware::ImuConfig config = firmware::config_from_profile(*firmware::find_profile("icm-42688-p"));
  config.encoding = firmware::Encoding::Fd;
  config.node = kNode;
  config.bus_base = kBusBase;
  config.seed = seed;
  firmware::ImuEmulator imu;
  EXPECT_EQ(imu.configure(config), firmware::ConfigError::None);
  std::vector<board::FaultSpec> specs;
  for (const std::string& text : faults) specs.push_back(board::parse_fault(text));
  board::FaultInjector injector(specs, seed, config.encoding, kBusBase, kNode, false);
  std::vector<Tick> ticks(samples);
  for (std::size_t k = 0; k < samples; ++k) {
    EXPECT_EQ(imu.step(ticks[k].out), firmware::StepResult::Ok);
    board::TickFrames now;
    injector.apply(k, ticks[k].out, now);
    for (std::size_t f = 0; f < now.count; ++f) {
      ticks[k].sample_frames += now.frames[f].id == vimu::protocol::frame_id(kBusBase, kNode, FrameKind::FdSample) ? 1U : 0U;
    }
  }
  last_counts = injector.counts();
  return ticks;
}

TEST(BoardLinux, DropEveryTenthLosesExactlyThoseSampleFrames) {
  const auto ticks = run({"drop:every=10"}, 100);
  for (std::size_t k = 0; k < ticks.size(); ++k) EXPECT_EQ(ticks[k].sample_frames, (k > 0 && k % 10 == 0) ? 0U : 1U) << k;
  EXPECT_EQ(last_counts.events[static_cast<std::size_t>(board::FaultKind::Drop)], 9U);  // samples 10, 20, ..., 90
}

TEST(BoardLinux, DuplicateSendsTheSampleFrameTwice) {
  const auto ticks = run({"duplicate:at=3;17"}, 30);
  for (std::size_t k = 0; k < ticks.size(); ++k) EXPECT_EQ(ticks[k].sample_frames, (k == 3 || k == 17) ? 2U : 1U) << k;
  EXPECT_EQ(last_counts.events[static_cast<std::size_t>(board::FaultKind::Duplicate)], 2U);
}

TEST(BoardLinux, StuckHoldsTheAxisAtThePreviousValue) {
  const auto clean = run({}, 20);
  const auto stuck = run({"stuck:axis=accel_z,length=3,at=8"}, 20);
  for (std::size_t k = 0; k < 20; ++k) {
    const bool held = k >= 8 && k < 11;
    EXPECT_EQ(stuck[k].out.sample.accel_fs_q31[2], held ? clean[7].out.sample.accel_fs_q31[2] : clean[k].out.sample.accel_fs_q31[2]) << k;
    EXPECT_EQ(stuck[k].out.sample.gyro_fs_q31, clean[k].out.sample.gyro_fs_q31) << k;  // the other axes untouched
  }
}

TEST(BoardLinux, TheSameSeedGivesTheSameFaults) {
  const auto a = run({"corrupt:rate=0.2,bits=2"}, 200, 5), b = run({"corrupt:rate=0.2,bits=2"}, 200, 5);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].out.frames[0].data, b[k].out.frames[0].data) << k;
}

TEST(BoardLinux, ABadFaultIsRefusedByName) {
  EXPECT_THROW(board::parse_fault("melt:rate=0.1"), std::invalid_argument);
  EXPECT_THROW(board::parse_fault("drop:rate=2"), std::invalid_argument);
  EXPECT_THROW(board::parse_fault("stuck:axis=gyro_w"), std::invalid_argument);
}

}  // namespace
