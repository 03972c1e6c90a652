#include "vimu/host/motion/reference_imu.hpp"

#include <cmath>
#include <fstream>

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
  if (read_gravity_line(path, gravity_m_s2_)) gravity_source_ = "of " + path;
  const trajectory::Trajectory truth = trajectory::read_trajectory(path, options.read);
  spline::FitOptions fit_options;
  fit_options.knot_spacing_ns = options.knot_spacing_ns;
  spline::FitResult fit = spline::fit_pose_spline(truth.poses, fit_options);
  spline_ = std::move(fit.spline);
  residual_ = fit.residual;
  poses_ = truth.poses.size();
  start_ns_ = truth.poses.front().time_ns;
  end_ns_ = std::min(truth.poses.back().time_ns, spline_.end_ns());
}

void ReferenceImu::at(std::int64_t time_ns, double out[6]) const {
  const spline::IdealImu imu = spline::ideal_imu(spline_.evaluate(time_ns), Eigen::Vector3d(0, 0, -gravity_m_s2_));
  for (int i = 0; i < 3; ++i) {
    out[i] = imu.gyro_rad_s[i];
    out[i + 3] = imu.specific_force_m_s2[i];
  }
}

}  // namespace vimu::host::motion
