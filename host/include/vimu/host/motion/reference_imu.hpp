#pragma once
// The ideal IMU of a known motion, for analysing the noise of a moving IMU as the residual
// measured - ideal: a trajectory file (TUM, EuRoC ground truth, or `vimu emulate --truth`'s
// EuRoC state CSV, whose "# gravity_m_s2:" line gives the world's gravity) fitted by the same
// spline `vimu synth` uses (host/spline), its body rate and specific force evaluated at each
// sample time. The body frame is the IMU frame (as in EuRoC ground truth and vimu's own files).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vimu/host/spline/spline_fit.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"

namespace vimu::host::motion {

struct ReferenceOptions {
  std::int64_t knot_spacing_ns = 50'000'000;  // vimu synth's default
  double gravity_m_s2 = 9.81;                 // world z up; a truth file's own value wins
  trajectory::TrajectoryReadOptions read;
};

class ReferenceImu {
 public:
  // Throws trajectory::DatasetError (or std::invalid_argument from the fit) naming the file.
  ReferenceImu(const std::string& path, const ReferenceOptions& options);
  // From poses already read (`gravity_m_s2` the world's).
  ReferenceImu(const trajectory::Trajectory& truth, const ReferenceOptions& options, double gravity_m_s2);

  std::int64_t start_ns() const { return start_ns_; }
  std::int64_t end_ns() const { return end_ns_; }
  bool covers(std::int64_t time_ns) const { return time_ns >= start_ns_ && time_ns <= end_ns_; }
  // gyro x y z (rad/s), specific force x y z (m/s^2) at a covered time.
  void at(std::int64_t time_ns, double out[6]) const;
  // The pose (position, orientation body to world) at a covered time.
  spline::PoseStamp pose(std::int64_t time_ns) const;
  double gravity_m_s2() const { return gravity_m_s2_; }

 private:
  void fit(const trajectory::Trajectory& truth, const ReferenceOptions& options);

  spline::PoseSpline spline_;
  std::int64_t start_ns_ = 0, end_ns_ = 0;
  double gravity_m_s2_ = 9.81;
};

// The same for a file that may still grow (`vimu emulate --truth` while it runs) or is long:
// rows are read as the samples need them and a window of them (window_s, from a little
// before the sample time) is fitted; the last margin_s before the newest row are not used
// (the spline's end is free). Memory and fit time are bounded by the window.
class GrowingReference {
 public:
  GrowingReference(std::string path, ReferenceOptions options, double window_s = 60, double margin_s = 0.25);
  // True when the reference covers this sample time, reading what the file has gained and
  // refitting when it is needed. Throws trajectory::DatasetError naming the file.
  bool covers(std::int64_t time_ns);
  void at(std::int64_t time_ns, double out[6]) const { imu_->at(time_ns, out); }
  spline::PoseStamp pose(std::int64_t time_ns) const { return imu_->pose(time_ns); }
  double gravity_m_s2() const { return gravity_m_s2_; }

 private:
  bool read_until(std::int64_t time_ns);  // false: at the end of the file for now
  void refit(std::int64_t time_ns);

  std::string path_;
  ReferenceOptions options_;
  std::int64_t window_ns_, margin_ns_, lead_ns_;
  std::uint64_t offset_ = 0;                                // bytes of the file consumed
  std::string header_;                                      // comment lines (the format and gravity line)
  std::vector<std::pair<std::int64_t, std::string>> rows_;  // (time, line), oldest first
  std::optional<ReferenceImu> imu_;
  std::int64_t fitted_until_ns_ = 0;                    // the last usable time of the fit
  std::int64_t fitted_first_ = 0, fitted_last_ = 0;     // the rows of the fit
  static constexpr std::int64_t kPollNs = 100'000'000;  // look for new rows at most every 0.1 s of sample time
  std::int64_t last_poll_ns_ = 0;
  bool polled_ = false;
  double gravity_m_s2_ = 9.81;
};

}  // namespace vimu::host::motion
