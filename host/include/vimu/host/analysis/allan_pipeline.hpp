#pragma once
// The stages behind `vimu allan`'s reader, one sample at a time with bounded memory: the
// residual against a reference (--reference), the outlier screen, the still detector, and the
// segmented Allan estimators. Made at the first sample, when the rate and the channels' scales
// are known. The first two run on the caller's thread, the detector and the estimators on a
// second one (SampleHandoff), so that reading and estimating share two cores.
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "vimu/host/io/record_reader.hpp"
#include "vimu/host/analysis/noise_report.hpp"
#include "vimu/host/analysis/sample_handoff.hpp"
#include "vimu/host/allan/segmented_allan.hpp"
#include "vimu/host/motion/outlier_screen.hpp"
#include "vimu/host/motion/reference_imu.hpp"
#include "vimu/host/motion/still_detector.hpp"

namespace vimu::host::analysis {

struct PipelineOptions {
  bool detect_motion = true;  // --motion auto (on rates and forces only)
  unsigned levels_per_octave = 8;
  std::uint64_t overlap = 64;
};

// Every channel's merged estimates (still runs, or the residual against a reference), kept
// block means and the white noise while moving, from one streaming pass.
struct Estimates {
  io::SeriesInfo info;
  std::vector<std::vector<allan::LevelEstimate>> merged;
  std::vector<std::vector<allan::BlockSeries>> blocks;  // SI
  std::vector<MotionReport> motion;
  std::vector<std::pair<std::int64_t, std::int64_t>> still_runs;  // first and last sample time (ns), at most 1000
  std::uint64_t still_run_count = 0;
};

class Pipeline {
 public:
  Pipeline(PipelineOptions options, const motion::ReferenceImu* reference) : options_(options), reference_(reference) {}

  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void add(const io::SeriesInfo& info, std::int64_t time_ns, const std::int64_t* values);
  void gap();
  // Throws io::InputError when a reference covers none of the record.
  Estimates finish(io::SeriesInfo info);

 private:
  // The second thread's side: screened rows with their record times, and the gaps.
  struct Back {
    Pipeline& pipeline;
    void sample(std::int64_t time_ns, const std::int64_t* values) { pipeline.detect(time_ns, values); }
    void segment_break() { pipeline.detector_gap(); }
  };
  void start(const io::SeriesInfo& info);
  void screened(const std::int64_t* values, std::uint64_t index);
  void detect(std::int64_t time_ns, const std::int64_t* values);
  void detector_gap();
  void outlier(const motion::Outlier& found);
  std::int64_t time_of(std::uint64_t index) const;
  void note_still(std::uint64_t index);
  void close_run();

  static constexpr std::size_t kMaxListedRuns = 1000;
  static constexpr std::size_t kTimeRing = 8192;  // > the screen's rows held
  PipelineOptions options_;
  io::SeriesInfo info_;
  const motion::ReferenceImu* reference_;
  double period_ns_ = 0;
  std::vector<std::int64_t> screen_times_;  // ring: the record time of each screened row (caller's thread)
  std::uint64_t screened_ = 0;
  std::vector<std::pair<std::uint64_t, std::int64_t>> pieces_;  // (first detector index, its record time)
  bool new_piece_ = true, in_run_ = false, detect_ = false;
  std::uint64_t pushed_ = 0, run_start_ = 0, last_still_ = 0, run_count_ = 0;
  std::int64_t first_time_ns_ = 0;
  std::vector<std::pair<std::int64_t, std::int64_t>> runs_;
  io::OutlierReport outliers_;
  std::optional<allan::SegmentedAllan> allan_;
  std::optional<motion::OutlierScreen> screen_;
  std::optional<motion::StillDetector> detector_;
  Back back_{*this};
  std::optional<SampleHandoff<Back>> handoff_;
  std::vector<std::int64_t> residual_;
  std::vector<std::int64_t> lowest_, highest_;  // raw values, for the peaks
  std::uint64_t outside_ = 0;
  bool outside_now_ = false;
};

}  // namespace vimu::host::analysis
