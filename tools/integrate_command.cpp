// vimu integrate: dead reckoning of an IMU CSV (EuRoC imu0) with Euler, midpoint and RK4
// from the ground truth's state at the first sample, optionally minus the ground truth's
// biases; writes a TUM trajectory per method and the position and attitude error against
// the ground truth over time (no alignment: the errors are what the integration made).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "options/number_option.hpp"
#include "allan_report.hpp"
#include "commands.hpp"
#include "euroc_format.hpp"
#include "vimu/host/geometry/so3.hpp"
#include "vimu/host/integration/strapdown.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"
#include "vimu/host/units.hpp"

namespace vimu::tools {
namespace {

namespace integration = host::integration;
namespace trajectory = host::trajectory;

struct IntegrateSettings {
  std::string dataset;
  std::string imu;
  std::string groundtruth;
  std::string output;
  std::vector<std::string> methods{"euler", "midpoint", "rk4"};
  bool subtract_bias = false;
  double gravity_m_s2 = 9.81;
  double duration_s = 0;  // 0: all
  bool plot = false;
};

integration::Method parse_method(const std::string& name) {
  if (name == "euler") return integration::Method::Euler;
  if (name == "midpoint") return integration::Method::Midpoint;
  if (name == "rk4") return integration::Method::Rk4;
  throw std::runtime_error("unknown method '" + name + "' (euler, midpoint, rk4)");
}

std::string tum_line(std::int64_t time_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return fmt::format("{}.{:09d} {:.9f} {:.9f} {:.9f} {:.12f} {:.12f} {:.12f} {:.12f}\n", time_ns / 1000000000,
                     time_ns % 1000000000, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
}

struct MethodRun {
  integration::Method method;
  integration::SampledIntegrator integrator;
  std::unique_ptr<CheckedFile> tum;
  double final_position_error = 0, max_position_error = 0, sum_squared_position = 0;
  double final_attitude_error = 0, max_attitude_error = 0;
};

int run_integrate(IntegrateSettings settings) {
  namespace fs = std::filesystem;
  if (!settings.dataset.empty()) {
    const fs::path mav = fs::path(settings.dataset) / "mav0";
    if (settings.imu.empty()) settings.imu = (mav / "imu0" / "data.csv").string();
    if (settings.groundtruth.empty()) settings.groundtruth = (mav / "state_groundtruth_estimate0" / "data.csv").string();
    if (settings.output.empty()) settings.output = (fs::path(settings.dataset) / "integration").string();
  }
  if (settings.imu.empty() || settings.groundtruth.empty()) {
    throw std::runtime_error("give a EuRoC dataset folder, or --imu and --groundtruth");
  }
  if (settings.output.empty()) throw std::runtime_error("give --output DIR for the trajectories and the error report");
  if (!(settings.gravity_m_s2 > 0 && settings.gravity_m_s2 < 100)) throw std::runtime_error("--gravity must be in (0, 100) m/s^2");
  if (settings.methods.empty()) throw std::runtime_error("--methods is empty");

  trajectory::TrajectoryReadOptions read;
  read.max_gap_s = 1e9;  // the ground truth is sampled, not splined: gaps only lower its density
  read.min_poses = 2;
  const trajectory::Trajectory truth = trajectory::read_trajectory(settings.groundtruth, read);
  if (truth.extras.empty()) {
    throw std::runtime_error(settings.groundtruth + ": the initial velocity is needed: give a EuRoC state CSV (p, q, v, b_w, b_a)");
  }
  const std::vector<trajectory::ImuRow> imu = trajectory::read_euroc_imu(settings.imu);
  std::size_t first = 0;
  while (first < imu.size() && imu[first].time_ns < truth.poses.front().time_ns) ++first;
  std::size_t last = imu.size();
  while (last > first && imu[last - 1].time_ns > truth.poses.back().time_ns) --last;
  if (settings.duration_s > 0) {
    const auto limit = imu[first].time_ns + static_cast<std::int64_t>(std::llround(settings.duration_s * 1e9));
    while (last > first && imu[last - 1].time_ns > limit) --last;
  }
  if (last < first + 2) throw std::runtime_error("the IMU file and the ground truth share fewer than 2 samples in time");

  fs::create_directories(settings.output);
  const std::int64_t t0 = imu[first].time_ns;
  integration::NavState initial;
  const host::spline::PoseStamp pose = trajectory::interpolate_pose(truth, t0);
  initial.time_ns = t0;
  initial.orientation = pose.orientation;
  initial.position_m = pose.position_m;
  initial.velocity_m_s = trajectory::interpolate_extras(truth, t0).velocity_m_s;
  const Eigen::Vector3d gravity(0, 0, -settings.gravity_m_s2);

  std::vector<MethodRun> runs;
  for (const std::string& name : settings.methods) {
    const integration::Method method = parse_method(name);
    MethodRun run{method, integration::SampledIntegrator(method, gravity), nullptr};
    run.integrator.reset(initial);
    run.tum = std::make_unique<CheckedFile>((fs::path(settings.output) / (name + ".tum")).string());
    run.tum->write("# vimu integrate " + name + " (TUM: t[s] tx ty tz qx qy qz qw)\n");
    runs.push_back(std::move(run));
  }
  CheckedFile truth_tum((fs::path(settings.output) / "groundtruth.tum").string());
  truth_tum.write("# ground truth at the IMU times (TUM)\n");
  CheckedFile errors((fs::path(settings.output) / "errors.csv").string());
  std::string header = "time_s";
  for (const std::string& name : settings.methods) header += fmt::format(",{0}_position_error_m,{0}_attitude_error_deg", name);
  errors.write(header + "\n");

  for (std::size_t k = first; k < last; ++k) {
    const trajectory::ImuRow& row = imu[k];
    integration::ImuSampleInput sample{row.time_ns, {row.gyro_rad_s, row.accel_m_s2}};
    if (settings.subtract_bias) {
      const trajectory::StateExtras e = trajectory::interpolate_extras(truth, row.time_ns);
      sample.value.gyro_rad_s -= e.gyro_bias_rad_s;
      sample.value.accel_m_s2 -= e.accel_bias_m_s2;
    }
    const host::spline::PoseStamp reference = trajectory::interpolate_pose(truth, row.time_ns);
    truth_tum.write(tum_line(row.time_ns, reference.position_m, reference.orientation));
    std::string line = fmt::format("{:.9f}", static_cast<double>(row.time_ns - t0) * 1e-9);
    for (MethodRun& run : runs) {
      const integration::NavState& state = run.integrator.add(sample);
      run.tum->write(tum_line(row.time_ns, state.position_m, state.orientation));
      const double position_error = (state.position_m - reference.position_m).norm();
      const double attitude_error =
          host::geometry::quaternion_log(reference.orientation.conjugate() * state.orientation).norm() * 180 / host::kPi;
      run.final_position_error = position_error;
      run.final_attitude_error = attitude_error;
      run.max_position_error = std::max(run.max_position_error, position_error);
      run.max_attitude_error = std::max(run.max_attitude_error, attitude_error);
      run.sum_squared_position += position_error * position_error;
      line += fmt::format(",{:.9g},{:.9g}", position_error, attitude_error);
    }
    errors.write(line + "\n");
  }
  truth_tum.close();
  errors.close();
  const std::size_t samples = last - first;
  const double duration = static_cast<double>(imu[last - 1].time_ns - t0) * 1e-9;
  fmt::print("integrated {} samples over {:.3f} s from the ground truth at t = {} ns{}\n", samples, duration, t0,
             settings.subtract_bias ? ", ground-truth biases subtracted" : "");
  fmt::print("{:<9} {:>16} {:>14} {:>14} {:>17} {:>15}\n", "method", "final pos err m", "max pos err m", "RMS pos err m",
             "final att err deg", "max att err deg");
  std::string json = fmt::format("{{\"samples\": {}, \"duration_s\": {:.6f}, \"subtract_bias\": {}, \"methods\": {{", samples,
                                 duration, settings.subtract_bias ? "true" : "false");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    MethodRun& run = runs[i];
    run.tum->close();
    const double rms = std::sqrt(run.sum_squared_position / static_cast<double>(samples));
    fmt::print("{:<9} {:>16.6g} {:>14.6g} {:>14.6g} {:>17.6g} {:>15.6g}\n", integration::method_name(run.method),
               run.final_position_error, run.max_position_error, rms, run.final_attitude_error, run.max_attitude_error);
    json += fmt::format("{}\"{}\": {{\"final_position_error_m\": {:.9g}, \"max_position_error_m\": {:.9g}, "
                        "\"rms_position_error_m\": {:.9g}, \"final_attitude_error_deg\": {:.9g}, \"max_attitude_error_deg\": {:.9g}}}",
                        i > 0 ? ", " : "", integration::method_name(run.method), run.final_position_error,
                        run.max_position_error, rms, run.final_attitude_error, run.max_attitude_error);
  }
  json += "}}\n";
  write_whole_file((fs::path(settings.output) / "report.json").string(), json);
  std::string names;
  for (const std::string& name : settings.methods) names += name + ".tum, ";
  fmt::print("wrote {}: {}groundtruth.tum, errors.csv, report.json\n", settings.output, names);
  if (settings.plot) run_plot_script("integration_plot.py", {settings.output});
  return kExitOk;
}

}  // namespace

Command add_integrate_command(CLI::App& app) {
  auto settings = std::make_shared<IntegrateSettings>();
  CLI::App* command = app.add_subcommand(
      "integrate", "Integrate a EuRoC IMU CSV with Euler, midpoint and RK4 from the ground truth; trajectories and errors vs time");
  command->add_option("dataset", settings->dataset, "EuRoC dataset folder (mav0/imu0 and mav0/state_groundtruth_estimate0)");
  command->add_option("--imu", settings->imu, "EuRoC imu0 CSV (default: DATASET/mav0/imu0/data.csv)");
  command->add_option("--groundtruth", settings->groundtruth,
                      "EuRoC state CSV with velocity (default: DATASET/mav0/state_groundtruth_estimate0/data.csv)");
  command->add_option("--output", settings->output, "folder for the results (default: DATASET/integration)");
  command->add_option("--methods", settings->methods, "euler, midpoint, rk4")->delimiter(',')->capture_default_str();
  command->add_flag("--subtract-bias", settings->subtract_bias, "subtract the ground truth's gyro and accel biases first");
  add_number_option(*command, "--gravity", settings->gravity_m_s2, "gravity magnitude in m/s^2 (world z up)", {0.0, kMaxGravity_m_s2})->capture_default_str();
  add_number_option(*command, "--duration", settings->duration_s, "integrate only the first this many seconds (0: all)",
                    {0.0, kMaxDuration_s});
  command->add_flag("--plot", settings->plot, "also draw the plots (as vimu plot integration OUTPUT)");
  return {command, [settings] { return run_integrate(*settings); }};
}

}  // namespace vimu::tools
