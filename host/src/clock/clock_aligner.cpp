#include "vimu/host/clock/clock_aligner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vimu::host::clock {
namespace {

// Two-sided 97.5 % quantiles of Student's t for 1..30 degrees of freedom.
constexpr double kStudentT975[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                   2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                   2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
double student_t975(std::size_t dof) {
  return dof == 0 ? std::numeric_limits<double>::infinity() : dof <= 30 ? kStudentT975[dof - 1] : 1.96 + 2.4 / static_cast<double>(dof);
}

template <std::size_t N>
double median_of(std::array<double, N>& values, std::size_t n) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(values.begin(), middle, values.begin() + static_cast<std::ptrdiff_t>(n));
  if (n % 2 == 1) return *middle;
  const double upper = *middle;
  const double lower = *std::max_element(values.begin(), middle);
  return (lower + upper) / 2;
}

constexpr double kMinimumResidualFloorNs = 100'000;  // window minima within 100 us of the line are never outliers
constexpr std::size_t kMinimumWindowsForValid = 5;

}  // namespace

void ClockAligner::new_epoch() {
  started_ = false;
  settled_ = false;
  count_ = 0;
  next_ = 0;
  current_valid_ = false;
  fitted_ = false;
  valid_ = false;
  used_ = 0;
  step_candidate_ = false;
}

double ClockAligner::model_gap(double sensor_rel) const {
  if (valid_) return intercept_ + rate_ * sensor_rel;
  // Offset only: the lower envelope of the recent windows (and of everything while the
  // first windows fill, which takes in the newest sample of a backlog burst).
  double gap = current_valid_ ? current_.gap : std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i <= std::min<std::size_t>(count_, 2); ++i) {
    gap = std::min(gap, minima_[(next_ + kWindows - i) % kWindows].gap);
  }
  if (count_ < 2) gap = std::min(gap, min_gap_);
  return std::isfinite(gap) ? gap : min_gap_;
}

bool ClockAligner::observe_step(std::int64_t sensor_ns, double excess_ns, bool fast) {
  if (std::fabs(excess_ns) <= static_cast<double>(options_.step_threshold_ns)) {
    step_candidate_ = false;  // a delay spike that ended, or a backlog that drained
    return false;
  }
  if (fast) return step_candidate_;  // catching up: neither for nor against a step
  const bool positive = excess_ns > 0;
  if (!step_candidate_ || positive != step_positive_) {
    step_candidate_ = true;
    step_positive_ = positive;
    step_start_sensor_ = sensor_ns;
    step_min_excess_ = excess_ns;
    return true;
  }
  // Delays only add: the smallest excess over the candidate is the step.
  step_min_excess_ = std::min(step_min_excess_, excess_ns);
  if (sensor_ns - step_start_sensor_ >= options_.step_confirm_ns) {
    const auto step = static_cast<std::int64_t>(std::llround(step_min_excess_));
    correction_ns_ += step;
    last_step_ns_ = step;
    ++steps_;
    step_candidate_ = false;
  }
  return true;
}

void ClockAligner::add(std::int64_t sensor_ns, std::int64_t receive_ns) {
  const std::int64_t host_ns = receive_ns - correction_ns_;
  if (!started_) {
    started_ = true;
    ++epochs_;
    sensor_origin_ = sensor_ns;
    host_origin_ = host_ns;
    last_sensor_ = sensor_ns;
    last_host_ = host_ns;
    min_gap_ = 0;
    window_start_ = sensor_ns;
    current_ = {0, 0};
    current_valid_ = true;
    return;
  }
  const std::int64_t sensor_step = sensor_ns - last_sensor_;
  const bool fast = sensor_step <= 0 || host_ns - last_host_ < sensor_step / 2;  // faster than half real time
  if (fast) {
    ++burst_samples_;
  } else {
    settled_ = true;
  }
  last_sensor_ = sensor_ns;
  last_host_ = host_ns;
  const double rel = static_cast<double>(sensor_ns - sensor_origin_);
  const double gap = static_cast<double>(host_ns - host_origin_) - rel;
  if (settled_ && observe_step(sensor_ns, gap - model_gap(rel), fast)) return;
  min_gap_ = std::min(min_gap_, gap);
  if (sensor_ns - window_start_ >= options_.window_ns) {
    if (current_valid_) {
      minima_[next_] = current_;
      next_ = (next_ + 1) % kWindows;
      if (count_ < kWindows) ++count_;
    }
    current_valid_ = false;
    window_start_ = sensor_ns;
    fit();
  }
  if (!fast && (!current_valid_ || gap < current_.gap)) {
    current_ = {rel, gap};
    current_valid_ = true;
  }
}

void ClockAligner::fit() {
  const std::size_t n = count_;
  fitted_ = false;
  valid_ = false;
  used_ = 0;
  if (n < 2) return;
  std::array<double, kWindows> x{}, y{}, work{}, slopes{};
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = minima_[i].sensor;
    y[i] = minima_[i].gap;
  }
  // Repeated median (Siegel): the median over i of the median slope from point i.
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t m = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i && x[j] != x[i]) work[m++] = (y[j] - y[i]) / (x[j] - x[i]);
    }
    slopes[i] = m > 0 ? median_of(work, m) : 0.0;
  }
  const double robust_slope = median_of(slopes, n);
  for (std::size_t i = 0; i < n; ++i) work[i] = y[i] - robust_slope * x[i];
  const double robust_intercept = median_of(work, n);
  std::array<double, kWindows> residual{};
  for (std::size_t i = 0; i < n; ++i) {
    residual[i] = y[i] - robust_intercept - robust_slope * x[i];
    work[i] = std::fabs(residual[i]);
  }
  const double scale = 1.4826 * median_of(work, n);
  const double limit = std::max(5 * scale, kMinimumResidualFloorNs);
  // Least squares on the windows the robust line keeps.
  double mean_x = 0, mean_y = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::fabs(residual[i]) > limit) continue;
    mean_x += x[i];
    mean_y += y[i];
    ++used_;
  }
  if (used_ < 2) return;
  mean_x /= static_cast<double>(used_);
  mean_y /= static_cast<double>(used_);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::fabs(residual[i]) > limit) continue;
    sxx += (x[i] - mean_x) * (x[i] - mean_x);
    sxy += (x[i] - mean_x) * (y[i] - mean_y);
  }
  if (!(sxx > 0)) return;
  rate_ = sxy / sxx;
  intercept_ = mean_y - rate_ * mean_x;
  fitted_ = true;
  double ssr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::fabs(residual[i]) > limit) continue;
    const double r = y[i] - intercept_ - rate_ * x[i];
    ssr += r * r;
  }
  half_width_ppm_ = std::numeric_limits<double>::infinity();
  if (used_ >= 3) {
    const double se = std::sqrt(ssr / static_cast<double>(used_ - 2) / sxx);
    half_width_ppm_ = student_t975(used_ - 2) * se * 1e6;
  }
  valid_ = used_ >= kMinimumWindowsForValid && half_width_ppm_ <= options_.valid_half_width_ppm;
}

std::int64_t ClockAligner::host_time_ns(std::int64_t sensor_ns) const {
  if (!started_) return sensor_ns;
  const double rel = static_cast<double>(sensor_ns - sensor_origin_);
  return host_origin_ + static_cast<std::int64_t>(std::llround(rel + model_gap(rel)));
}

ClockEstimate ClockAligner::estimate() const {
  ClockEstimate e;
  e.windows = count_;
  e.windows_used = used_;
  e.burst_samples = burst_samples_;
  e.receive_steps = steps_;
  e.receive_step_total_ns = correction_ns_;
  e.last_step_ns = last_step_ns_;
  e.epochs = epochs_;
  e.drift_half_width_ppm = fitted_ ? half_width_ppm_ : std::numeric_limits<double>::infinity();
  e.offset_ns = static_cast<double>(host_origin_ - sensor_origin_) + model_gap(0);
  if (!fitted_) return e;
  e.valid = valid_;
  // host = s (1 + rate) + ...: d(sensor)/d(host) = 1 / (1 + rate).
  e.drift_ppm = (1.0 / (1.0 + rate_) - 1.0) * 1e6;
  return e;
}

}  // namespace vimu::host::clock
