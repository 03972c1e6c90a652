#include "vimu/host/io/initial_state.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/core.h>

#include "vimu/host/io/input_file.hpp"
#include "vimu/host/text/line_reader.hpp"
#include "vimu/host/trajectory/euroc_format.hpp"
#include "vimu/host/units.hpp"

namespace vimu::host::io {
namespace {

std::vector<double> numbers(const std::string& line) {
  std::vector<double> values;
  const char* p = line.data();
  const char* end = p + line.size();
  while (p < end) {
    while (p < end && (*p == ',' || *p == ' ')) ++p;
    if (p == end) break;
    double value = 0;
    const auto result = std::from_chars(p, end, value);
    if (result.ec != std::errc()) break;
    values.push_back(value);
    p = result.ptr;
  }
  return values;
}

}  // namespace

InitialState read_initial_state(const std::string& path) {
  InputFile file(path, "initial state");
  text::LineReader lines(file.stream(), path);
  InitialState result;
  const std::string comment = trajectory::kGravityComment;
  std::string_view view;
  while (lines.next_line(view)) {
    const std::string line(view);
    const std::uint64_t number = lines.line_number();
    if (line.rfind(comment, 0) == 0) {
      const std::vector<double> g = numbers(line.substr(comment.size()));
      if (g.size() != 1 || !(g[0] > 0 && g[0] < 100)) throw std::runtime_error(fmt::format("{}:{}: bad gravity comment", path, number));
      result.gravity_m_s2 = g[0];
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    const std::vector<double> v = numbers(line);
    if (v.size() < 11) throw std::runtime_error(fmt::format("{}:{}: expected an EuRoC state row (t, p, q, v)", path, number));
    for (double value : v) {
      if (!std::isfinite(value)) throw std::runtime_error(fmt::format("{}:{}: a value is not finite", path, number));
    }
    const Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
    if (std::fabs(q.norm() - 1) > 1e-3) throw std::runtime_error(fmt::format("{}:{}: the quaternion is not of unit length", path, number));
    result.state.position_m = {v[1], v[2], v[3]};
    result.state.orientation = q.normalized();
    result.state.velocity_m_s = {v[8], v[9], v[10]};
    return result;
  }
  throw std::runtime_error(path + ": no state row");
}

integration::NavState initial_pose(const std::vector<double>& v) {
  if (v.size() != 7 && v.size() != 10) throw std::runtime_error("--initial-pose needs x,y,z,qw,qx,qy,qz[,vx,vy,vz]");
  for (double value : v) {
    if (!std::isfinite(value)) throw std::runtime_error("--initial-pose: every value must be a finite number");
  }
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (std::fabs(q.norm() - 1) > 1e-3) throw std::runtime_error("--initial-pose: the quaternion is not of unit length");
  integration::NavState state;
  state.position_m = {v[0], v[1], v[2]};
  state.orientation = q.normalized();
  if (v.size() == 10) state.velocity_m_s = {v[7], v[8], v[9]};
  return state;
}

daemon::Gravity choose_gravity(const GravityChoice& choice, const ProfileGravity* profile) {
  daemon::Gravity g;
  if (choice.option == "measured") {
    g.measure_at_alignment = true;
    g.source = "measured at alignment";
    return g;
  }
  if (!choice.option.empty()) {
    double value = 0;
    const auto [end, error] = std::from_chars(choice.option.data(), choice.option.data() + choice.option.size(), value);
    if (error != std::errc() || end != choice.option.data() + choice.option.size() || !(value > 0 && value < 100)) {
      throw std::runtime_error("--gravity '" + choice.option + "': give m/s^2 in (0, 100) or 'measured'");
    }
    g.m_s2 = value;
    g.source = "--gravity";
    return g;
  }
  if (choice.from_file) {
    g.m_s2 = *choice.from_file;
    g.source = "from " + choice.file;
    return g;
  }
  if (profile != nullptr) {
    g.m_s2 = profile->m_s2;
    g.source = "profile " + profile->profile_name;
    return g;
  }
  g.m_s2 = kStandardGravity_m_s2;
  g.source = "standard (the node names no known profile)";
  return g;
}

}  // namespace vimu::host::io
