// vimu integrate: dead reckoning of an IMU CSV (EuRoC imu0) with Euler, midpoint and RK4
// from the ground truth's state at the first sample, optionally minus the ground truth's
// biases; writes a TUM trajectory per method and the position and attitude error against
// the ground truth over time (no alignment: the errors are what the integration made).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "options/cli.hpp"
#include "allan_report.hpp"
#include "commands.hpp"
#include "vimu/host/io/path_guard.hpp"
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
  double max_gap_s = 0.1;
  bool plot = false;
};

integration::Method parse_method(const std::string& name) {
  if (name == "euler") return integration::Method::Euler;
  if (name == "midpoint") return integration::Method::Midpoint;
  if (name == "rk4") return integration::Method::Rk4;
  throw std::runtime_error("unknown method '" + name + "' (euler, midpoint, rk4)");
}

std::string tum_line(std::int64_t time_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return fmt::format("{}.{:09d} {:.9f} {:.9f} {:.9f} {:.12f} {:.12f} {:.12f} {:.12f}\n", time_ns / 1000000000, time_ns % 1000000000, p.x(),
                     p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
}

void resolve_paths(IntegrateSettings& settings) {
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
  if (settings.methods.empty()) throw std::runtime_error("--methods is empty");
}

// The inputs and the IMU samples [first, last) inside the ground truth (and --duration).
struct Inputs {
  trajectory::Trajectory truth;
  std::vector<trajectory::ImuRow> imu;
  std::size_t first = 0, last = 0;
};

Inputs read_inputs(const IntegrateSettings& settings) {
  Inputs in;
  trajectory::TrajectoryReadOptions read;
  read.max_gap_s = 1e9;  // the ground truth is sampled, not splined: gaps only lower its density
  read.min_poses = 2;
  in.truth = trajectory::read_trajectory(settings.groundtruth, read);
  for (const std::string& note : in.truth.report.notes) fmt::print(stderr, "vimu integrate: {}: {}\n", settings.groundtruth, note);
  if (in.truth.extras.empty()) {
    throw std::runtime_error(settings.groundtruth + ": the initial velocity is needed: give a EuRoC state CSV (p, q, v, b_w, b_a)");
  }
  std::vector<std::string> notes;
  in.imu = trajectory::read_euroc_imu(settings.imu, &notes);
  for (const std::string& note : notes) fmt::print(stderr, "vimu integrate: {}\n", note);
  const auto& imu = in.imu;
  std::size_t first = 0;
  while (first < imu.size() && imu[first].time_ns < in.truth.poses.front().time_ns) ++first;
  std::size_t last = imu.size();
  while (last > first && imu[last - 1].time_ns > in.truth.poses.back().time_ns) --last;
  if (first > 0 || last < imu.size()) {
    fmt::print(stderr, "vimu integrate: {} IMU samples before and {} after the ground truth are not integrated\n", first,
               imu.size() - last);
  }
  if (settings.duration_s > 0 && last > first) {
    const auto limit = imu[first].time_ns + static_cast<std::int64_t>(std::llround(settings.duration_s * 1e9));
    while (last > first && imu[last - 1].time_ns > limit) --last;
  }
  if (last < first + 2) throw std::runtime_error("the IMU file and the ground truth share fewer than 2 samples in time");
  // A gap in the IMU record cannot be integrated across: the motion in it is unknown, and
  // the integrator would take one step of the gap's length. Refuse rather than hide it.
  // The step after the last integrated sample counts too: a jump there is why it is the last.
  const std::size_t end = std::min(imu.size(), last + 1);
  const trajectory::TimeGaps gaps = trajectory::find_time_gaps(std::span(imu).subspan(first, end - first), 2.0);
  if (gaps.longest_s > settings.max_gap_s) {
    throw std::runtime_error(
        fmt::format("{}: {}; a gap over --max-gap {} s cannot be integrated across: split the record "
                    "there or raise --max-gap",
                    settings.imu, gaps.describe(), settings.max_gap_s));
  }
  if (gaps.count > 0) fmt::print(stderr, "vimu integrate: {}: {} (under --max-gap: integrated across)\n", settings.imu, gaps.describe());
  in.first = first;
  in.last = last;
  return in;
}

// One method's trajectory and error summary.
struct MethodRun {
  integration::Method method;
  integration::SampledIntegrator integrator;
  std::unique_ptr<CheckedFile> tum;
  double final_position_error = 0, max_position_error = 0, sum_squared_position = 0;
  double final_attitude_error = 0, max_attitude_error = 0;
};

std::vector<MethodRun> start_runs(const IntegrateSettings& settings, const Inputs& in) {
  namespace fs = std::filesystem;
  const std::int64_t t0 = in.imu[in.first].time_ns;
  integration::NavState initial;
  const host::spline::PoseStamp pose = trajectory::interpolate_pose(in.truth, t0);
  initial.time_ns = t0;
  initial.orientation = pose.orientation;
  initial.position_m = pose.position_m;
  initial.velocity_m_s = trajectory::interpolate_extras(in.truth, t0).velocity_m_s;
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
  return runs;
}

void integrate_all(const IntegrateSettings& settings, const Inputs& in, std::vector<MethodRun>& runs) {
  namespace fs = std::filesystem;
  CheckedFile truth_tum((fs::path(settings.output) / "groundtruth.tum").string());
  truth_tum.write("# ground truth at the IMU times (TUM)\n");
  CheckedFile errors((fs::path(settings.output) / "errors.csv").string());
  std::string header = "time_s";
  for (const std::string& name : settings.methods) header += fmt::format(",{0}_position_error_m,{0}_attitude_error_deg", name);
  errors.write(header + "\n");
  const std::int64_t t0 = in.imu[in.first].time_ns;
  for (std::size_t k = in.first; k < in.last; ++k) {
    const trajectory::ImuRow& row = in.imu[k];
    integration::ImuSampleInput sample{row.time_ns, {row.gyro_rad_s, row.accel_m_s2}};
    if (settings.subtract_bias) {
      const trajectory::StateExtras e = trajectory::interpolate_extras(in.truth, row.time_ns);
      sample.value.gyro_rad_s -= e.gyro_bias_rad_s;
      sample.value.accel_m_s2 -= e.accel_bias_m_s2;
    }
    const host::spline::PoseStamp reference = trajectory::interpolate_pose(in.truth, row.time_ns);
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
}

void report(const IntegrateSettings& settings, const Inputs& in, std::vector<MethodRun>& runs) {
  const std::size_t samples = in.last - in.first;
  const std::int64_t t0 = in.imu[in.first].time_ns;
  const double duration = static_cast<double>(in.imu[in.last - 1].time_ns - t0) * 1e-9;
  fmt::print("integrated {} samples over {:.3f} s from the ground truth at t = {} ns{}\n", samples, duration, t0,
             settings.subtract_bias ? ", ground-truth biases subtracted" : "");
  fmt::print("{:<9} {:>16} {:>14} {:>14} {:>17} {:>15}\n", "method", "final pos err m", "max pos err m", "RMS pos err m",
             "final att err deg", "max att err deg");
  nlohmann::ordered_json json = {{"samples", samples}, {"duration_s", duration}, {"subtract_bias", settings.subtract_bias}};
  json["methods"] = nlohmann::ordered_json::object();
  for (MethodRun& run : runs) {
    run.tum->close();
    const double rms = std::sqrt(run.sum_squared_position / static_cast<double>(samples));
    fmt::print("{:<9} {:>16.6g} {:>14.6g} {:>14.6g} {:>17.6g} {:>15.6g}\n", integration::method_name(run.method), run.final_position_error,
               run.max_position_error, rms, run.final_attitude_error, run.max_attitude_error);
    json["methods"][integration::method_name(run.method)] = {{"final_position_error_m", run.final_position_error},
                                                             {"max_position_error_m", run.max_position_error},
                                                             {"rms_position_error_m", rms},
                                                             {"final_attitude_error_deg", run.final_attitude_error},
                                                             {"max_attitude_error_deg", run.max_attitude_error}};
  }
  write_whole_file((std::filesystem::path(settings.output) / "report.json").string(), json.dump(2) + "\n");
  std::string names;
  for (const std::string& name : settings.methods) names += name + ".tum, ";
  fmt::print("wrote {}: {}groundtruth.tum, errors.csv, report.json\n", settings.output, names);
}

int run_integrate(IntegrateSettings settings) {
  resolve_paths(settings);
  std::vector<host::io::NamedPath> outputs;
  for (const std::string& name : {std::string("groundtruth.tum"), std::string("errors.csv"), std::string("report.json")}) {
    outputs.push_back({"--output's " + name, (std::filesystem::path(settings.output) / name).string()});
  }
  for (const std::string& method : settings.methods) {
    outputs.push_back({"--output's " + method + ".tum", (std::filesystem::path(settings.output) / (method + ".tum")).string()});
  }
  host::io::refuse_outputs_over_inputs({{"--imu", settings.imu}, {"--groundtruth", settings.groundtruth}}, outputs);
  const Inputs in = read_inputs(settings);
  std::filesystem::create_directories(settings.output);
  std::vector<MethodRun> runs = start_runs(settings, in);
  integrate_all(settings, in, runs);
  report(settings, in, runs);
  if (settings.plot) run_plot_script("integration_plot.py", {settings.output});
  return kExitOk;
}

}  // namespace

Command add_integrate_command(cli::App& app) {
  auto settings = std::make_shared<IntegrateSettings>();
  cli::App* command = app.add_subcommand(
      "integrate", "Integrate a EuRoC IMU CSV with Euler, midpoint and RK4 from the ground truth; trajectories and errors vs time");
  command->add_option("dataset", settings->dataset, "EuRoC dataset folder (mav0/imu0 and mav0/state_groundtruth_estimate0)");
  command->add_option("--imu", settings->imu, "EuRoC imu0 CSV (default: DATASET/mav0/imu0/data.csv)");
  command->add_option("--groundtruth", settings->groundtruth,
                      "EuRoC state CSV with velocity (default: DATASET/mav0/state_groundtruth_estimate0/data.csv)");
  command->add_option("--output", settings->output, "folder for the results (default: DATASET/integration)");
  command->add_option("--methods", settings->methods, "euler, midpoint, rk4")->delimiter(',')->capture_default_str();
  command->add_flag("--subtract-bias", settings->subtract_bias, "subtract the ground truth's gyro and accel biases first");
  add_number_option(*command, "--gravity", settings->gravity_m_s2, "gravity magnitude in m/s^2 (world z up)", {0.0, kMaxGravity_m_s2})
      ->capture_default_str();
  add_number_option(*command, "--duration", settings->duration_s, "integrate only the first this many seconds (0: all)",
                    {0.0, kMaxDuration_s});
  add_number_option(*command, "--max-gap", settings->max_gap_s,
                    "refuse an IMU record with a longer step between samples (seconds): it cannot be integrated across", {0.0, 3600.0})
      ->capture_default_str();
  command->add_flag("--plot", settings->plot, "also draw the plots (as vimu plot integration OUTPUT)");
  return {command, [settings] { return run_integrate(*settings); }};
}

}  // namespace vimu::tools
