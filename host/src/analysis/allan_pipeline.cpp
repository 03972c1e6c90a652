#include "vimu/host/analysis/allan_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

namespace vimu::host::analysis {

void Pipeline::add(const io::SeriesInfo& current, std::int64_t time_ns, const std::int64_t* values) {
  if (!detector_) {
    info_ = current;  // the channels' scales and rate as the first sample has them (settled by then)
    start(info_);
  }
  const io::SeriesInfo& info = info_;
  for (std::size_t c = 0; c < info.channels.size(); ++c) {
    lowest_[c] = std::min(lowest_[c], values[c]);
    highest_[c] = std::max(highest_[c], values[c]);
  }
  if (reference_ != nullptr) {
    if (!reference_->covers(time_ns)) {
      ++outside_;
      if (!outside_now_) gap();
      outside_now_ = true;
      return;
    }
    outside_now_ = false;
    double ideal[6];
    reference_->at(time_ns, ideal);
    for (std::size_t c = 0; c < info.channels.size(); ++c) {
      const io::Channel& ch = info.channels[c];
      residual_[c] = values[c] - std::llround((ideal[c] - ch.offset) / ch.scale);
    }
    values = residual_.data();
  }
  if (screened_ == 0) first_time_ns_ = time_ns;
  screen_times_[screened_++ % kTimeRing] = time_ns;
  screen_->push(values);
}

void Pipeline::gap() {
  if (!screen_) return;
  screen_->gap();
  handoff_->segment_break();
}

void Pipeline::detector_gap() {
  detector_->gap();
  new_piece_ = true;
}

Estimates Pipeline::finish(io::SeriesInfo info) {
  Estimates out;
  out.info = std::move(info);
  if (screen_) {
    screen_->finish();
    handoff_->finish();  // rethrows what the second thread threw
  }
  if (reference_ != nullptr && pushed_ == 0) {
    throw io::InputError(fmt::format(
        "--reference: its time range [{:.9f}, {:.9f}] s covers none of the record's {} samples "
        "(the same clock is needed: the record's timestamps)",
        static_cast<double>(reference_->start_ns()) * 1e-9, static_cast<double>(reference_->end_ns()) * 1e-9, out.info.samples));
  }
  if (!detector_) return out;
  detector_->finish();
  out.info.outliers = std::move(outliers_);
  out.info.first_time_ns = first_time_ns_;
  for (std::size_t c = 0; c < out.info.channels.size(); ++c) {
    const io::Channel& ch = out.info.channels[c];
    const double low = ch.offset + static_cast<double>(lowest_[c]) * ch.scale,
                 high = ch.offset + static_cast<double>(highest_[c]) * ch.scale;
    out.info.peak_abs.push_back(std::max(std::fabs(low), std::fabs(high)));
  }
  out.still_runs = std::move(runs_);
  out.still_run_count = run_count_;
  const double rate = out.info.rate_hz;
  for (std::size_t c = 0; c < out.info.channels.size(); ++c) {
    out.merged.push_back(allan_->levels(c));
    out.blocks.push_back(allan_->blocks(c, out.info.channels[c].scale));
    MotionReport m;
    m.mode = reference_ != nullptr ? "reference" : !options_.detect_motion ? "still" : detect_ ? "detect" : "whole";
    m.still_s = static_cast<double>(detector_->still_samples()) / rate;
    m.moving_s = static_cast<double>(detector_->moving_samples()) / rate;
    m.still_runs = detector_->still_runs();
    m.still_samples = detector_->still_samples();
    m.outside_reference = outside_;
    m.full_fit = detector_->still_samples() >= kMinimumFitSamples && !out.merged.back().empty();
    m.differences = detector_->difference_noise(c).estimate(1.0 / rate, out.info.channels[c].scale);
    out.motion.push_back(m);
  }
  return out;
}

void Pipeline::start(const io::SeriesInfo& info) {
  const std::size_t channels = info.channels.size();
  std::vector<double> rounding(channels, 0.0), floor(channels, 1.0);
  for (std::size_t c = 0; c < channels; ++c) {
    const io::Channel& ch = info.channels[c];
    if (ch.lsb > 0 && ch.scale > 0) {
      rounding[c] = (ch.lsb / ch.scale) * (ch.lsb / ch.scale) / 12;
      floor[c] = std::max(1.0, ch.lsb / ch.scale);
    }
  }
  allan_.emplace(channels, allan::EstimatorOptions{options_.levels_per_octave, options_.overlap});
  motion::StillOptions still;
  // Still and moving are told apart on rates and forces only: a clock's or any other
  // record's excursions are its noise, analysed whole.
  detect_ = options_.detect_motion && reference_ == nullptr &&
            std::all_of(info.channels.begin(), info.channels.end(),
                        [](const io::Channel& ch) { return ch.unit == "rad/s" || ch.unit == "m/s^2"; });
  still.detect = detect_;
  period_ns_ = 1e9 / info.rate_hz;
  detector_.emplace(
      channels, info.rate_hz, rounding, still,
      [this](const std::int64_t* v, std::uint64_t index) {
        allan_->push(v);
        note_still(index);
      },
      [this] {
        allan_->end_segment();
        close_run();
      });
  motion::OutlierOptions screening;
  static_assert(kTimeRing > 4096 + 16, "the time ring must outlast the screen's rows");
  screen_.emplace(
      channels, floor, screening, [this](const std::int64_t* v, std::uint64_t index) { screened(v, index); },
      [this](const motion::Outlier& found) { outlier(found); });
  outliers_.threshold_sigmas = screening.threshold_sigmas;
  screen_times_.assign(kTimeRing, 0);
  handoff_.emplace(back_, channels);
  residual_.assign(channels, 0);
  lowest_.assign(channels, std::numeric_limits<std::int64_t>::max());
  highest_.assign(channels, std::numeric_limits<std::int64_t>::min());
}

void Pipeline::screened(const std::int64_t* values, std::uint64_t index) { handoff_->sample(screen_times_[index % kTimeRing], values); }

void Pipeline::detect(std::int64_t time_ns, const std::int64_t* values) {
  if (new_piece_) pieces_.push_back({pushed_, time_ns});
  new_piece_ = false;
  ++pushed_;
  detector_->push(values);
}

void Pipeline::outlier(const motion::Outlier& found) {
  if (outliers_.count++ < io::OutlierReport::kListed) {
    outliers_.listed.push_back({screen_times_[found.index % kTimeRing], found.channel, found.sigmas});
  }
}

// The record time of the detector's index-th sample (its piece's start plus whole periods).
std::int64_t Pipeline::time_of(std::uint64_t index) const {
  auto piece = std::upper_bound(pieces_.begin(), pieces_.end(), index, [](std::uint64_t i, const auto& p) { return i < p.first; });
  --piece;
  return piece->second + std::llround(static_cast<double>(index - piece->first) * period_ns_);
}

void Pipeline::note_still(std::uint64_t index) {
  if (!in_run_ || index != last_still_ + 1) {
    close_run();
    in_run_ = true;
    run_start_ = index;
  }
  last_still_ = index;
}

void Pipeline::close_run() {
  if (!in_run_) return;
  in_run_ = false;
  ++run_count_;
  if (runs_.size() < kMaxListedRuns) runs_.push_back({time_of(run_start_), time_of(last_still_)});
}

}  // namespace vimu::host::analysis
