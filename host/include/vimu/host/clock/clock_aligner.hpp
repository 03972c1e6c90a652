#pragma once
// Sensor-to-host clock alignment, online and in fixed memory.
//
// Each sample gives a pair (sensor time s, host receive time h) with h = offset + s / (1 + d)
// + delay, where d is the sensor clock's rate error and delay >= 0 is transport and
// scheduling jitter. The lower envelope of h - s carries offset and drift: per window of
// window_ns the pair with the smallest h - s is kept (a minimum-delay filter), and a line is
// fitted by least squares through the last kWindows minima. Jitter only ever adds delay, so
// the minima sit within a fraction of the jitter of the true line.
//
// Also the unwrapping of classic CAN's 32-bit microsecond sensor time.
#include <array>
#include <cstddef>
#include <cstdint>

namespace vimu::host::clock {

// Classic frames carry the sensor time as microseconds modulo 2^32 (wraps every 71.6 min).
class MicrosecondUnwrapper {
 public:
  std::int64_t unwrap_ns(std::uint32_t time_us);

 private:
  bool started_ = false;
  std::uint32_t last_ = 0;
  std::int64_t unwrapped_us_ = 0;
};

struct ClockEstimate {
  bool valid = false;       // at least two windows: drift known
  double drift_ppm = 0;     // sensor clock rate error against the host clock (+: sensor fast)
  double offset_ns = 0;     // host - sensor at the reference sensor time, minimum delay
  std::size_t windows = 0;  // minima in the fit
};

class ClockAligner {
 public:
  static constexpr std::size_t kWindows = 64;
  explicit ClockAligner(std::int64_t window_ns = 1'000'000'000) : window_ns_(window_ns) {}

  void add(std::int64_t sensor_ns, std::int64_t host_ns);
  // The host time of a sensor time, from the current estimate (offset only until valid).
  std::int64_t host_time_ns(std::int64_t sensor_ns) const;
  ClockEstimate estimate() const;

 private:
  struct Minimum {
    double sensor = 0;  // relative to the first sensor time, ns
    double gap = 0;     // (h - h0) - (s - s0), ns
  };
  void fit();

  std::int64_t window_ns_;
  bool started_ = false;
  std::int64_t sensor_origin_ = 0, host_origin_ = 0;
  std::int64_t window_start_ = 0;  // sensor time the current window began
  Minimum current_{};
  bool current_valid_ = false;
  std::array<Minimum, kWindows> minima_{};
  std::size_t count_ = 0, next_ = 0;
  double intercept_ = 0, rate_ = 0;  // the fitted line: gap = intercept + rate * (s - s0)
  bool fitted_ = false;
};

}  // namespace vimu::host::clock
