#pragma once
// Sensor-to-host clock alignment, online and in fixed memory.
//
// Each sample gives a pair (sensor time s, receive time h) with h = offset + s / (1 + d) +
// delay, where d is the sensor clock's rate error and delay >= 0 is transport and
// scheduling jitter. The lower envelope of gap = h - s carries offset and drift: per window
// of window_ns the pair with the smallest gap is kept (a minimum-delay filter), and a line is
// fitted through the last kWindows minima: a repeated-median line (robust to a third of the
// windows being wrong), its outliers removed, then least squares on the rest, whose slope's
// standard error gives the drift interval. The estimate is *valid* only when that 95 %
// interval is within valid_half_width_ppm.
//
// What the field adds, and what the aligner does about it:
// - a backlog burst (a host that joins a running stream, or restarts, reads seconds of
//   queued samples at once): samples arriving faster than half real time are not clock
//   observations; the offset comes from the newest of them (settled() says when one sample
//   arrived in real time);
// - a receive-clock step (NTP, a log that jumps): excess delays beyond step_threshold_ns,
//   sustained for step_confirm_ns of sensor time at real-time pace, are a step; it is
//   counted and taken out of later receive times, so host times stay continuous;
// - a sensor restart (new epoch from the stream guard): the sensor time base is new; offset
//   and drift are learned again from the new epoch's windows (not valid until they say so).
#include <array>
#include <cstddef>
#include <cstdint>

namespace vimu::host::clock {

struct ClockEstimate {
  bool valid = false;                      // the drift's 95 % interval is within the stated bound
  double drift_ppm = 0;                    // sensor clock rate error against the host clock (+: sensor fast)
  double drift_half_width_ppm = 0;         // 95 % interval half-width (infinite until three windows)
  double offset_ns = 0;                    // host - sensor at the reference sensor time, minimum delay
  std::size_t windows = 0;                 // minima in the ring
  std::size_t windows_used = 0;            // of those, kept by the robust fit
  std::uint64_t burst_samples = 0;         // samples that arrived faster than real time (backlog)
  std::uint64_t receive_steps = 0;         // receive-clock steps detected
  std::int64_t receive_step_total_ns = 0;  // their sum (taken out of receive times)
  std::int64_t last_step_ns = 0;
  std::uint32_t epochs = 0;  // sensor time bases seen (1 + restarts)
};

class ClockAligner {
 public:
  static constexpr std::size_t kWindows = 64;
  struct Options {
    std::int64_t window_ns = 1'000'000'000;
    double valid_half_width_ppm = 10.0;
    std::int64_t step_threshold_ns = 50'000'000;
    std::int64_t step_confirm_ns = 500'000'000;
  };
  ClockAligner() : ClockAligner(Options{}) {}
  explicit ClockAligner(Options options) : options_(options) {}

  // One sample: its sensor time (increasing within an epoch) and the host receive time.
  void add(std::int64_t sensor_ns, std::int64_t receive_ns);
  // The sensor's time base restarted (a new epoch): learn offset and drift again.
  void new_epoch();
  // An offset is known from a sample that arrived at real-time pace (not in a backlog burst).
  bool settled() const { return settled_; }
  // The host time of a sensor time of the current epoch (offset only until valid).
  std::int64_t host_time_ns(std::int64_t sensor_ns) const;
  ClockEstimate estimate() const;
  // Receive times are corrected by this (the sum of detected steps).
  std::int64_t step_correction_ns() const { return correction_ns_; }

 private:
  struct Minimum {
    double sensor = 0;  // relative to the epoch's first sensor time, ns
    double gap = 0;     // (h - h0) - (s - s0), ns
  };
  void fit();
  double model_gap(double sensor_rel) const;
  bool observe_step(std::int64_t sensor_ns, double excess_ns, bool fast);

  Options options_;
  bool started_ = false;
  bool settled_ = false;
  std::int64_t sensor_origin_ = 0, host_origin_ = 0;
  std::int64_t last_sensor_ = 0, last_host_ = 0;
  double min_gap_ = 0;  // smallest gap of the epoch so far (the offset before a fit)
  std::int64_t window_start_ = 0;
  Minimum current_{};
  bool current_valid_ = false;
  std::array<Minimum, kWindows> minima_{};
  std::size_t count_ = 0, next_ = 0;
  double intercept_ = 0, rate_ = 0;  // the fitted line: gap = intercept + rate * (s - s0)
  bool fitted_ = false;
  double half_width_ppm_ = 0;
  std::size_t used_ = 0;
  bool valid_ = false;
  std::uint64_t burst_samples_ = 0;
  // Receive-clock steps.
  std::int64_t correction_ns_ = 0;
  std::uint64_t steps_ = 0;
  std::int64_t last_step_ns_ = 0;
  bool step_candidate_ = false;
  bool step_positive_ = false;
  std::int64_t step_start_sensor_ = 0;
  double step_min_excess_ = 0;
  std::uint32_t epochs_ = 0;
};

}  // namespace vimu::host::clock
