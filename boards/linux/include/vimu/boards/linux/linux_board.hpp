#pragma once
// The Linux board: what runs the firmware core behind `vimu emulate` on a PC. The tick clock
// (real time on CLOCK_MONOTONIC, or as fast as the link takes), the link (SocketCAN, serial or
// pty, candump log), fault injection, the GPIO sync lines, the run's report. Sample k is due at
// t0 + k / rate; the frames depend only on the seed and the configuration (INFO frames too are
// scheduled by sample count), never on the link or on OS timing. tools/ parses the command line
// into RunSettings; file formats (the truth CSV, a motion feed) stay there, behind the two
// interfaces below.
#include <cstdint>
#include <string>
#include <vector>

#include "vimu/boards/linux/fault_injector.hpp"
#include "vimu/drivers/link_spec.hpp"
#include "vimu/firmware/imu_emulator.hpp"

namespace vimu::boards::linux_board {

// Ideal motion from outside (MotionKind::Feed): one truth sample per tick; false at its end.
class TruthFeed {
 public:
  virtual ~TruthFeed() = default;
  virtual bool next(firmware::TruthSample& out) = 0;
};

// Sees every emitted sample (e.g. writes the ground truth).
class SampleObserver {
 public:
  virtual ~SampleObserver() = default;
  virtual void on_sample(const firmware::StepOutput& out) = 0;
  virtual void close() {}
};

// GPIO lines (libgpiod); empty chip = none. Offsets and widths already parsed.
struct GpioSettings {
  std::string chip;
  bool data_ready = false;
  unsigned data_ready_line = 0;
  std::int64_t data_ready_width_ns = 8000;
  bool camera_trigger = false;
  unsigned camera_line = 0;
  std::uint32_t camera_divider = 1;
  std::int64_t camera_width_ns = 100000;
  bool sync_in = false;
  unsigned sync_in_line = 0;
  std::string sync_log;  // CSV of sync-in edges and the samples that carry them
};

struct RunSettings {
  drivers::LinkSpec link;
  std::uint64_t samples = 0;
  bool realtime = true;
  std::vector<FaultSpec> faults;
  GpioSettings gpio;
  double spin_us = 200;  // real time: poll the clock for the last part of each period
  int priority = 0;      // SCHED_FIFO when permitted
  bool lock_memory = false;
  double wait_reader_s = 30;  // pty: wait for a reader
  std::string log_interface = "vcan0";
  std::uint32_t bitrate = 1000000;  // for the link-capacity check
  std::uint32_t data_bitrate = 5000000;
  std::string report_json;
  bool fail_on_drop = false;
};

// The highest output rate the board runs.
inline constexpr std::uint32_t kMaxRateHz = 10000;

// Runs the core with `config` (its encoding is the link's) until `samples` samples, the feed's
// end or SIGINT/SIGTERM. Prints the run's summary on stderr. Returns the exit status; throws
// std::runtime_error naming the problem (link, configuration, GPIO, files).
int run(firmware::ImuConfig config, const RunSettings& settings, TruthFeed* feed, SampleObserver* observer);

}  // namespace vimu::boards::linux_board
