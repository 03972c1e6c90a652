#include "vimu/host/daemon/noise_monitor.hpp"

#include <cmath>

namespace vimu::host::daemon {
namespace {

constexpr double kGapPeriods = 1.5;  // a sensor-time step longer than this is a gap (as vimu allan)

TermStatus term_status(const allan::ParameterEstimate& p, const char* source) {
  TermStatus t;
  t.identified = p.identified;
  t.source = source;
  if (p.identified) {
    t.estimate = p.estimate;
    t.low = p.low;
  }
  if (std::isfinite(p.high) && p.high > 0) t.high = p.high;
  return t;
}

}  // namespace

NoiseMonitor::NoiseMonitor(Quanta quanta, double rate_hz, std::shared_ptr<motion::GrowingReference> reference, bool detect)
    : quanta_(quanta),
      rate_hz_(rate_hz > 0 ? rate_hz : 200),
      reference_(std::move(reference)),
      allan_(kChannels),
      detector_(
          kChannels, rate_hz_, {}, motion::StillOptions{detect && reference_ == nullptr},
          [this](const std::int64_t* v, std::uint64_t) { allan_.push(v); }, [this] { allan_.end_segment(); }) {}

void NoiseMonitor::add(const std::array<double, kChannels>& values, std::int64_t sensor_time_ns, std::uint32_t epoch) {
  ++samples_;
  const double period_ns = 1e9 / rate_hz_;
  const bool gap = have_last_ && (epoch != last_epoch_ || sensor_time_ns <= last_time_ns_ ||
                                  static_cast<double>(sensor_time_ns - last_time_ns_) > kGapPeriods * period_ns);
  if (gap) ++gaps_;
  have_last_ = true;
  last_time_ns_ = sensor_time_ns;
  last_epoch_ = epoch;
  if (reference_) {
    pending_.push_back({values, sensor_time_ns, gap});
    while (!pending_.empty()) {
      if (pending_.front().gap_before) detector_.gap();
      pending_.front().gap_before = false;
      if (reference_->covers(pending_.front().time_ns)) {
        analyse_residual(pending_.front());
      } else if (static_cast<double>(pending_.size()) > kMaxPendingS * rate_hz_ ||
                 pending_.back().time_ns - pending_.front().time_ns > static_cast<std::int64_t>(kMaxPendingS * 1e9)) {
        ++outside_reference_;  // the reference did not reach it in time
        if (!outside_now_) detector_.gap();
        outside_now_ = true;
      } else {
        break;  // wait for the reference to grow
      }
      pending_.pop_front();
    }
    return;
  }
  if (gap) detector_.gap();
  {
    if (!have_first_) {
      first_ = values;
      have_first_ = true;
    }
    for (std::size_t c = 0; c < kChannels; ++c) integers_[c] = std::llround((values[c] - first_[c]) / quanta_[c]);
  }
  detector_.push(integers_.data());
}

void NoiseMonitor::analyse_residual(const Pending& sample) {
  outside_now_ = false;
  double ideal[kChannels];
  reference_->at(sample.time_ns, ideal);
  for (std::size_t c = 0; c < kChannels; ++c) integers_[c] = std::llround((sample.values[c] - ideal[c]) / quanta_[c]);
  detector_.push(integers_.data());
}

NoiseSnapshot NoiseMonitor::snapshot(std::uint8_t node, double tau0_s) {
  NoiseSnapshot s;
  s.node = node;
  s.tau0_s = tau0_s;
  s.quantum = quanta_;
  for (std::size_t c = 0; c < kChannels; ++c) {
    s.levels[c] = allan_.levels(c);
    s.blocks[c] = allan_.blocks(c, quanta_[c]);
  }
  return s;
}

ChannelFits NoiseMonitor::fit(const NoiseSnapshot& snapshot) {
  ChannelFits fits;
  for (std::size_t c = 0; c < kChannels; ++c) {
    if (snapshot.levels[c].empty()) continue;  // no still data yet: nothing identified
    fits[c] = allan::fit_noise_model(snapshot.levels[c], snapshot.blocks[c], snapshot.tau0_s, snapshot.quantum[c]);
  }
  return fits;
}

MotionCounts NoiseMonitor::motion() const {
  MotionCounts m;
  m.still_s = static_cast<double>(detector_.still_samples()) / rate_hz_;
  m.moving_s = static_cast<double>(detector_.moving_samples()) / rate_hz_;
  m.moving_now = detector_.moving_now();
  m.gaps = gaps_;
  m.outside_reference = outside_reference_;
  m.reference = reference_ != nullptr;
  return m;
}

motion::DifferenceNoiseEstimate NoiseMonitor::differences(std::size_t channel) const {
  return detector_.difference_noise(channel).estimate(1.0 / rate_hz_, quanta_[channel]);
}

motion::NoiseSource NoiseMonitor::white_source(std::size_t channel, const motion::DifferenceNoiseEstimate& d) const {
  const MotionCounts m = motion();
  const bool fit_identifies = fitted_ && fits_[channel].parameters[allan::kWhite].identified;
  return motion::choose_white_source(m.reference, fit_identifies, m.still_s, m.moving_s, d.white.identified);
}

motion::NoiseSource NoiseMonitor::white_source(std::size_t channel) const { return white_source(channel, differences(channel)); }

ChannelNoise NoiseMonitor::channel_noise(std::size_t channel) const {
  ChannelNoise n;
  const motion::DifferenceNoiseEstimate d = differences(channel);
  const motion::NoiseSource source = white_source(channel, d);
  const char* fit_source = reference_ ? "reference" : "still";
  if (source == motion::NoiseSource::Differences) {
    n.white = term_status(d.white, "moving");
  } else if (fitted_) {
    n.white = term_status(fits_[channel].parameters[allan::kWhite], fit_source);
  }
  if (!fitted_) return n;
  const auto& p = fits_[channel].parameters;
  n.random_walk = term_status(p[allan::kRandomWalk], fit_source);
  n.bias_instability = term_status(p[allan::kBiasInstability], fit_source);
  return n;
}

std::size_t NoiseMonitor::state_bytes() const { return sizeof(*this) + allan_.state_bytes() + detector_.state_bytes(); }

}  // namespace vimu::host::daemon
