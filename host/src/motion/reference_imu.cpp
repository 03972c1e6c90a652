#include "vimu/host/motion/reference_imu.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace vimu::host::motion {
namespace {

// `# gravity_m_s2: 9.81` in the comment lines before the data (vimu emulate --truth).
bool read_gravity_line(const std::string& path, double& gravity) {
  std::ifstream in(path);
  std::string line;
  for (int i = 0; i < 20 && std::getline(in, line); ++i) {
    if (line.empty() || line[0] != '#') continue;
    const std::size_t at = line.find("gravity_m_s2:");
    if (at == std::string::npos) continue;
    char* end = nullptr;
    const std::string number = line.substr(at + 13);
    const double value = std::strtod(number.c_str(), &end);
    if (end == number.c_str() || !std::isfinite(value) || !(value > 0 && value < 100)) {
      throw trajectory::DatasetError(path + ": the gravity_m_s2 line holds no gravity in (0, 100) m/s^2: '" + line + "'");
    }
    gravity = value;
    return true;
  }
  return false;
}

}  // namespace

ReferenceImu::ReferenceImu(const std::string& path, const ReferenceOptions& options) : gravity_m_s2_(options.gravity_m_s2) {
  read_gravity_line(path, gravity_m_s2_);
  fit(trajectory::read_trajectory(path, options.read), options);
}

ReferenceImu::ReferenceImu(const trajectory::Trajectory& truth, const ReferenceOptions& options, double gravity_m_s2)
    : gravity_m_s2_(gravity_m_s2) {
  fit(truth, options);
}

void ReferenceImu::fit(const trajectory::Trajectory& truth, const ReferenceOptions& options) {
  spline::FitOptions fit_options;
  fit_options.knot_spacing_ns = options.knot_spacing_ns;
  spline_ = spline::fit_pose_spline(truth.poses, fit_options).spline;
  start_ns_ = truth.poses.front().time_ns;
  end_ns_ = std::min(truth.poses.back().time_ns, spline_.end_ns());
}

namespace {

// A row's time: EuRoC's integer nanoseconds, or TUM's seconds.
bool row_time(const std::string& line, std::int64_t& time_ns) {
  const std::size_t end = line.find_first_of(", \t");
  const std::string field = line.substr(0, end);
  if (field.empty()) return false;
  char* stop = nullptr;
  if (field.find('.') == std::string::npos && field.find('e') == std::string::npos) {
    const long long ns = std::strtoll(field.c_str(), &stop, 10);
    if (*stop != '\0') return false;
    time_ns = ns;
    return true;
  }
  const double s = std::strtod(field.c_str(), &stop);
  if (*stop != '\0' || !std::isfinite(s)) return false;
  time_ns = std::llround(s * 1e9);
  return true;
}

}  // namespace

GrowingReference::GrowingReference(std::string path, ReferenceOptions options, double window_s, double margin_s)
    : path_(std::move(path)),
      options_(options),
      window_ns_(std::llround(window_s * 1e9)),
      margin_ns_(std::llround(margin_s * 1e9)),
      lead_ns_(std::llround(window_s * 1e9 / 6)),
      gravity_m_s2_(options.gravity_m_s2) {
  std::ifstream probe(path_);
  if (!probe) throw trajectory::DatasetError(path_ + ": cannot open the reference");
  double gravity = 0;
  if (read_gravity_line(path_, gravity)) gravity_m_s2_ = gravity;
}

bool GrowingReference::read_until(std::int64_t time_ns) {
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw trajectory::DatasetError(path_ + ": cannot open the reference");
  in.seekg(static_cast<std::streamoff>(offset_));
  std::string line;
  while (rows_.empty() || rows_.back().first < time_ns) {
    if (!std::getline(in, line) || in.eof()) return false;  // no complete line (yet)
    offset_ += line.size() + 1;
    if (line.empty() || line[0] == '#') {
      if (rows_.empty()) header_ += line + "\n";
      continue;
    }
    std::int64_t t = 0;
    if (!row_time(line, t)) throw trajectory::DatasetError(path_ + ": a row without a time: '" + line.substr(0, 80) + "'");
    rows_.push_back({t, line});
  }
  return true;
}

void GrowingReference::refit(std::int64_t time_ns) {
  if (!rows_.empty() && time_ns < rows_.front().first) {  // the sender's clock went back: read again
    rows_.clear();
    header_.clear();
    offset_ = 0;
  }
  // Keep rows from a little before the sample; read up to the window's end (or what there is).
  const std::int64_t keep_from = time_ns - lead_ns_;
  std::size_t drop = 0;
  while (drop + 1 < rows_.size() && rows_[drop + 1].first <= keep_from) ++drop;
  rows_.erase(rows_.begin(), rows_.begin() + static_cast<std::ptrdiff_t>(drop));
  read_until(keep_from + window_ns_);
  if (rows_.size() < 10) return;
  if (imu_ && rows_.front().first == fitted_first_ && rows_.back().first == fitted_last_) return;  // nothing new
  std::string text = header_;
  for (const auto& row : rows_) text += row.second + "\n";
  std::istringstream stream(text);
  const trajectory::Trajectory truth = trajectory::read_trajectory(stream, path_, options_.read);
  imu_.emplace(truth, options_, gravity_m_s2_);
  fitted_first_ = rows_.front().first;
  fitted_last_ = rows_.back().first;
  // The spline's last knots are free (the file may still grow): not used.
  fitted_until_ns_ = imu_->end_ns() - margin_ns_;
}

bool GrowingReference::covers(std::int64_t time_ns) {
  if (imu_ && time_ns >= imu_->start_ns() && time_ns <= fitted_until_ns_) return true;
  // Outside the fitted part: look again at most every poll (in sample time), then refit around t.
  if (polled_ && time_ns >= last_poll_ns_ && time_ns - last_poll_ns_ < kPollNs) return false;
  polled_ = true;
  last_poll_ns_ = time_ns;
  refit(time_ns);
  return imu_ && time_ns >= imu_->start_ns() && time_ns <= fitted_until_ns_;
}

void ReferenceImu::at(std::int64_t time_ns, double out[6]) const {
  const spline::IdealImu imu = spline::ideal_imu(spline_.evaluate(time_ns), Eigen::Vector3d(0, 0, -gravity_m_s2_));
  for (int i = 0; i < 3; ++i) {
    out[i] = imu.gyro_rad_s[i];
    out[i + 3] = imu.specific_force_m_s2[i];
  }
}

spline::PoseStamp ReferenceImu::pose(std::int64_t time_ns) const {
  const spline::SplineState state = spline_.evaluate(time_ns);
  return {time_ns, state.position_m, state.orientation};
}

}  // namespace vimu::host::motion
