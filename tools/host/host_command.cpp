// vimu host: the receiving daemon, i.e. the host library (host/daemon/) wired to a link
// (drivers/) and to its sinks. This file parses arguments and connects the parts.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "../io/bag_output.hpp"
#include "options/cli.hpp"
#include "options/vio_options.hpp"
#include "../allan_report.hpp"
#include "../commands.hpp"
#include "../node_options.hpp"
#include "../profile_option.hpp"
#include "vimu/drivers/http/metrics_server.hpp"
#include "vimu/host/daemon/status_text.hpp"
#include "vimu/host/status/status_sinks.hpp"
#include "vimu/host/io/session_folder.hpp"
#include "../fixed_point_convert.hpp"
#include "vimu/host/io/initial_state.hpp"
#include "vimu/host/motion/reference_imu.hpp"
#include "vimu/drivers/candump_log.hpp"
#include "vimu/drivers/frame_link.hpp"
#include "vimu/drivers/frame_source.hpp"
#include "vimu/firmware/profiles.hpp"
#include "vimu/host/daemon/host_daemon.hpp"

namespace vimu::tools {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

// The Prometheus endpoint (drivers/http) serving the daemon's status text.
class MetricsSink final : public host::daemon::StatusSink {
 public:
  MetricsSink(const std::string& address, int port) : server_(address, port) {}
  void publish(const host::daemon::HostStatus& status) override { server_.publish(host::daemon::prometheus_text(status)); }

 private:
  drivers::http::MetricsServer server_;
};

struct HostSettings {
  VioChoice vio;
  std::string link;
  std::string nodes = "0-15";
  std::uint16_t bus_base = protocol::kDefaultBusBaseId;
  std::string profile;  // scales before INFO arrives
  std::string log_dir;
  BagOptions bag;
  double sync_s = 1.0;
  std::string status;  // JSON lines: file or "-"
  double refit_s = 10.0;
  std::string method = "rk4";
  double align_s = 1.0;
  double duration_s = 0;  // 0: until the stream ends or a signal
  std::string initial_state;
  std::string reference;
  std::string motion = "auto";
  std::vector<double> initial_pose;
  std::string gravity;  // "", "measured" or m/s^2
  bool plot = false;
  int metrics_port = 0;
  std::string metrics_bind = "127.0.0.1";
  std::vector<std::string> alarms;
  double late_ms = 10;
  double spike_factor = 12;
  bool exit_on_hangup = false;
  bool quiet = false;
  bool force = false;  // replace an earlier session in --log-dir
};

std::string default_log_dir() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char name[64];
  std::strftime(name, sizeof name, "vimu-host-%Y%m%d-%H%M%S", &local);
  return name;
}

host::integration::Method parse_method(const std::string& text) {
  if (text == "euler") return host::integration::Method::Euler;
  if (text == "midpoint") return host::integration::Method::Midpoint;
  if (text == "rk4") return host::integration::Method::Rk4;
  throw std::runtime_error("unknown integration method '" + text + "' (euler, midpoint, rk4)");
}

std::int64_t seconds_to_ns(double seconds) { return static_cast<std::int64_t>(seconds * 1e9); }

// The gravity of a node: the profile its INFO names is the firmware's table's.
host::daemon::Gravity gravity_for(const host::io::GravityChoice& choice, const protocol::DeviceInfo* info) {
  const firmware::DeviceProfile* profile = info != nullptr ? firmware::find_profile(info->profile_id) : nullptr;
  if (profile == nullptr) return host::io::choose_gravity(choice, nullptr);
  const host::io::ProfileGravity gravity{from_q32(profile->world_gravity_m_s2), std::string(profile->name)};
  return host::io::choose_gravity(choice, &gravity);
}

host::daemon::PipelineSettings pipeline_settings(const HostSettings& s, const std::string& log_dir, host::io::GravityChoice& gravity) {
  host::daemon::PipelineSettings p;
  p.log_dir = log_dir;
  p.sync_interval_ns = seconds_to_ns(s.sync_s);
  p.method = parse_method(s.method);
  p.align_ns = seconds_to_ns(s.align_s);
  p.checks = {s.spike_factor, seconds_to_ns(s.late_ms * 1e-3)};
  if (!s.initial_state.empty()) {
    const host::io::InitialState initial = host::io::read_initial_state(s.initial_state);
    p.initial_state = initial.state;
    p.initial_state_source = "of " + s.initial_state;
    gravity.from_file = initial.gravity_m_s2;
    gravity.file = s.initial_state;
  } else if (!s.initial_pose.empty()) {
    p.initial_state = host::io::initial_pose(s.initial_pose);
    p.initial_state_source = "given by --initial-pose";
  }
  if (!s.reference.empty()) {
    host::motion::ReferenceOptions options;
    // A number given by --gravity, else 9.81 (a truth file's own gravity line wins over both).
    char* end = nullptr;
    const double given = std::strtod(s.gravity.c_str(), &end);
    if (end != s.gravity.c_str() && *end == '\0' && given > 0 && given < 100) options.gravity_m_s2 = given;
    p.reference = std::make_shared<host::motion::GrowingReference>(s.reference, options);
  }
  p.detect_still = s.motion == "auto";
  p.bag = open_bag(s.bag);
  return p;
}

host::daemon::DaemonSettings daemon_settings(const HostSettings& s, const std::string& log_dir, const std::string& interface) {
  host::daemon::DaemonSettings d;
  d.receiver.bus.bus_base = s.bus_base;
  d.receiver.bus.node_mask = parse_node_list(s.nodes);
  if (!s.profile.empty()) d.receiver.bus.fallback_info = firmware::device_info(*firmware::find_profile(s.profile), 0);
  host::io::GravityChoice gravity{s.gravity, std::nullopt, ""};
  d.pipeline = pipeline_settings(s, log_dir, gravity);
  host::io::choose_gravity(gravity, nullptr);  // a bad --gravity stops here, before any frame
  d.gravity_for = [gravity](std::uint8_t, const protocol::DeviceInfo* info) { return gravity_for(gravity, info); };
  d.refit_interval_ns = seconds_to_ns(s.refit_s);
  d.frame_log_line = [interface](const protocol::CanFrame& frame, std::int64_t t) {
    return drivers::candump::format_line(t, interface, frame);
  };
  for (const std::string& text : s.alarms) d.alarms.push_back(host::daemon::parse_alarm(text));
  return d;
}

host::daemon::LinkStatus link_status(const drivers::FrameSource& source) {
  const drivers::SourceCounters& c = source.counters();
  return {source.interface_name(), c.reconnects, c.hangups, c.error_frames, c.interface_down, c.torn_lines, c.remote_frames};
}

// Receives until the stream ends, a signal, or --duration.
void receive_loop(const HostSettings& settings, drivers::FrameSource& source, host::daemon::HostDaemon& daemon) {
  std::uint16_t waiting_reported = 0;
  const std::int64_t started = drivers::monotonic_ns();
  bool more = true;
  while (more && !g_stop.load()) {
    more = source.poll(100, [&](const protocol::CanFrame& frame, std::int64_t t) { daemon.push(frame, t); });
    const std::uint16_t waiting = daemon.nodes_waiting_for_info();
    for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
      if (protocol::node_in_mask(waiting, node) && !protocol::node_in_mask(waiting_reported, node)) {
        fmt::print(stderr,
                   "vimu host: node {}: waiting for its INFO frame to know the scales (samples are counted, not "
                   "decoded, until then; --profile gives scales at once)\n",
                   node);
      }
    }
    waiting_reported = static_cast<std::uint16_t>(waiting_reported | waiting);
    const std::int64_t now = drivers::monotonic_ns();
    daemon.tick(now, drivers::realtime_ns(), link_status(source));
    if (settings.duration_s > 0 && now - started >= seconds_to_ns(settings.duration_s)) break;
  }
}

// Samples that came before the node's first INFO frame: counted by the decoder, not decoded.
void print_samples_without_scale(std::uint8_t node, const host::daemon::HostDaemon& daemon) {
  const std::uint64_t early = daemon.receiver().decoder().samples_without_scale(node);
  if (early == 0) return;
  fmt::print(stderr,
             "vimu host: node {}: {} more samples arrived before its first INFO frame and were not decoded (--profile gives "
             "scales at once)\n",
             node, early);
}

void print_node_summary(std::uint8_t node, const host::daemon::HostDaemon& daemon) {
  const host::clock::ClockEstimate clock = daemon.receiver().clock_estimate(node);
  const auto& c = daemon.receiver().decoder().classic_counters(node);
  const auto& f = daemon.receiver().decoder().fd_counters(node);
  fmt::print(stderr, "vimu host: node {}: {} samples ({} lost, {} incomplete, {} restarts); clock drift {}\n", node,
             daemon.pipeline(node)->samples(), c.samples_lost + f.samples_lost, c.samples_incomplete + f.samples_incomplete,
             c.restarts + f.restarts,
             clock.valid ? fmt::format("{:+.2f} +- {:.2f} ppm", clock.drift_ppm, clock.drift_half_width_ppm)
                         : std::string("not known within the bound"));
  print_samples_without_scale(node, daemon);
}

// The Kalibr imu.yaml and allan JSON (and plots) of one node's last noise fit.
void write_noise_report(const HostSettings& settings, const std::string& log_dir, std::uint8_t node,
                        const host::daemon::HostDaemon& daemon) {
  const host::daemon::NodePipeline& p = *daemon.pipeline(node);
  host::io::SeriesInfo info;
  const protocol::DeviceInfo* device = daemon.receiver().decoder().info(node);
  info.rate_hz = device != nullptr ? device->output_rate_hz : 200.0;
  info.samples = p.samples();
  std::vector<host::analysis::ChannelReport> reports;
  for (std::size_t c = 0; c < host::daemon::kChannels; ++c) {
    host::analysis::ChannelReport r;
    r.channel = {host::daemon::kChannelNames[c], c < 3 ? "rad/s" : "m/s^2", c < 3, p.noise().quantum(c), 0.0, ""};
    info.channels.push_back(r.channel);
    r.fit = p.noise().fits()[c];
    const host::daemon::MotionCounts motion = p.noise().motion();
    r.motion.mode = motion.reference ? "reference" : "detect";
    r.motion.still_s = motion.still_s;
    r.motion.moving_s = motion.moving_s;
    r.motion.outside_reference = motion.outside_reference;
    r.motion.differences = p.noise().differences(c);
    r.motion.full_fit = !r.fit.taus.empty();
    if (r.motion.full_fit) host::analysis::fit_channel(r, info.rate_hz);
    r.motion.white_source = host::analysis::choose_white_source(r);
    reports.push_back(std::move(r));
  }
  // The JSON always; the Kalibr yaml and the plot when the data allow (a node that never stood
  // still, without a reference, has no random walk bound and no Allan deviation): said so.
  ReportFiles json_only;
  json_only.vio = settings.vio.options();
  json_only.json = fmt::format("{}/allan{}.json", log_dir, node);
  write_files(info, reports, json_only);
  ReportFiles kalibr;
  kalibr.vio = settings.vio.options();
  std::string& kalibr_path = kalibr.noise_files[host::vio::index(host::vio::ImuNoiseFile::Kalibr)];
  kalibr_path = fmt::format("{}/imu{}.yaml", log_dir, node);
  try {
    write_files(info, reports, kalibr);
  } catch (const std::runtime_error& error) {
    fmt::print(stderr, "vimu host: node {}: {} not written: {} (no still data; give --reference the true motion)\n", node, kalibr_path,
               error.what());
  }
  if (!settings.plot) return;
  if (std::none_of(reports.begin(), reports.end(), [](const host::analysis::ChannelReport& r) { return !r.fit.taus.empty(); })) {
    fmt::print(stderr, "vimu host: node {}: no Allan deviation to plot (no still data)\n", node);
    return;
  }
  ReportFiles plot;
  plot.plot = fmt::format("{}/allan{}.png", log_dir, node);
  write_files(info, reports, plot);
}

void write_node_reports(const HostSettings& settings, const std::string& log_dir, const host::daemon::HostDaemon& daemon) {
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    const host::daemon::NodePipeline* p = daemon.pipeline(node);
    if (p == nullptr) continue;
    print_node_summary(node, daemon);
    if (p->noise().fitted()) write_noise_report(settings, log_dir, node, daemon);
    if (settings.plot) {
      std::vector<std::string> arguments = {p->trajectory_log_path(), fmt::format("{}/trajectory{}.png", log_dir, node)};
      if (!settings.initial_state.empty()) arguments.push_back(settings.initial_state);
      run_plot_script("trajectory_plot.py", arguments);
    }
  }
}

int run_host(const HostSettings& settings) {
  const std::string log_dir = settings.log_dir.empty() ? default_log_dir() : settings.log_dir;
  const drivers::LinkSpec spec = drivers::parse_link(settings.link);
  const bool replay = spec.kind == drivers::LinkKind::Candump || spec.kind == drivers::LinkKind::CandumpFd;
  const std::vector<host::io::NamedPath> inputs = {
      {"the recording", replay ? spec.target : ""}, {"--initial-state", settings.initial_state}, {"--reference", settings.reference}};
  host::io::refuse_outputs_over_inputs(inputs, {{"--status", settings.status}, {"--mcap", settings.bag.mcap}});
  host::io::prepare_session_folder(log_dir, inputs, settings.force);
  std::unique_ptr<drivers::FrameSource> source = drivers::open_frame_source(spec, {settings.exit_on_hangup});
  host::daemon::HostDaemon daemon(daemon_settings(settings, log_dir, source->interface_name()));
  std::optional<host::status::JsonLinesSink> json_lines;
  if (!settings.status.empty()) daemon.add_sink(&json_lines.emplace(settings.status));
  std::optional<host::status::LiveViewSink> view;
  if (isatty(STDERR_FILENO) != 0 && !settings.quiet) daemon.add_sink(&view.emplace());
  std::unique_ptr<MetricsSink> metrics;
  if (settings.metrics_port > 0) {
    metrics = std::make_unique<MetricsSink>(settings.metrics_bind, settings.metrics_port);
    daemon.add_sink(metrics.get());
  }
  host::status::AlarmLogSink alarm_log;
  daemon.add_sink(&alarm_log);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  receive_loop(settings, *source, daemon);
  daemon.finish(drivers::monotonic_ns(), drivers::realtime_ns(), link_status(*source));
  if (const auto& bag = daemon.settings().pipeline.bag) finish_bag(settings.bag, *bag);
  if (json_lines) json_lines->close();
  write_node_reports(settings, log_dir, daemon);
  fmt::print(stderr, "vimu host: {} frames; logs in {}/\n", daemon.frames(), log_dir);
  bool any_node = false;
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    any_node = any_node || daemon.pipeline(node) != nullptr;
    if (daemon.pipeline(node) == nullptr) print_samples_without_scale(node, daemon);
  }
  if (any_node) return kExitOk;
  fmt::print(stderr, "vimu host: no samples of the selected nodes (--nodes {}, --bus-base {:#x}) in {} frames\n", settings.nodes,
             settings.bus_base, daemon.frames());
  // A recording replayed that holds none of them is an input error; a live bus may just be quiet.
  return replay ? kExitFailure : kExitOk;
}

void add_host_options(cli::App& command, HostSettings& s) {
  command.add_option("--link", s.link, "can:IFACE | canfd:IFACE | serial:DEV[@BAUD] (a pty's path too) | candump:FILE (- = stdin)")
      ->required();
  add_nodes_option(command, s.nodes, "nodes to receive");
  add_bus_base_option(command, s.bus_base);
  add_profile_option(command, s.profile, "scales to use until a node's INFO frame arrives");
  command.add_option("--log-dir", s.log_dir, "where the logs go (default: a new vimu-host-DATE-TIME folder here)");
  add_bag_options(command, s.bag,
                  "/imuN (sensor_msgs/Imu at the aligned host time; covariance unknown: -1), /imuN/pose (integrated PoseStamped)");
  add_number_option(command, "--sync", s.sync_s, "seconds between fsyncs of the logs (at most this much is lost on a crash)", {0.0, 60.0})
      ->capture_default_str();
  command.add_option("--status", s.status, "JSON-lines status stream, once a second: a file, or - for stdout");
  add_number_option(command, "--refit", s.refit_s, "seconds between noise fits", {1.0, 3600.0})->capture_default_str();
  command.add_option("--method", s.method, "integration: euler | midpoint | rk4")->capture_default_str();
  add_number_option(command, "--align", s.align_s, "seconds of static alignment before integrating", {0.0, 3600.0})->capture_default_str();
  add_number_option(command, "--duration", s.duration_s, "stop after this many seconds (0: at the end of the stream or a signal)",
                    {0.0, kMaxDuration_s})
      ->capture_default_str();
  command
      .add_option("--initial-state", s.initial_state,
                  "EuRoC state CSV (e.g. vimu emulate --truth): its first row starts the integration instead of a static "
                  "alignment (and its '# gravity_m_s2:' line, if any, the gravity)")
      ->check(cli::ExistingFile);
  add_number_option(command, "--initial-pose", s.initial_pose,
                    "x,y,z,qw,qx,qy,qz[,vx,vy,vz] (world frame, m, unit quaternion body to world, m/s): start the integration "
                    "here instead of a static alignment",
                    {-1e9, 1e9})
      ->delimiter(',')
      ->excludes("--initial-state");
  command.add_option("--gravity", s.gravity,
                     "world gravity in m/s^2, or 'measured' (|mean specific force| at the alignment); default: the "
                     "--initial-state file's, else the profile the node's INFO names (its emulated world), else 9.80665");
  command
      .add_option("--reference", s.reference,
                  "the true motion on the sensor clock (vimu emulate --truth CSV, EuRoC ground truth or TUM): the noise "
                  "monitor analyses measured - ideal IMU (spline as vimu synth), every term while moving")
      ->check(cli::ExistingFile);
  command
      .add_option("--motion", s.motion,
                  "auto: the noise fit uses still periods only (white noise also from differences while moving); "
                  "still: the sensor is static, every sample enters the fit")
      ->check(cli::IsMember({"auto", "still"}))
      ->capture_default_str();
  command.add_flag("--plot", s.plot, "at exit, draw allanN.png and trajectoryN.png (against --initial-state's truth)");
  add_vio_options(command, s.vio);
  add_number_option(command, "--metrics", s.metrics_port, "serve Prometheus metrics at http://127.0.0.1:PORT/metrics (0: off)", {0, 65535})
      ->capture_default_str();
  command.add_option("--metrics-bind", s.metrics_bind, "address for --metrics (default loopback only)")->capture_default_str();
  command
      .add_option("--alarm", s.alarms,
                  "alarm: QUANTITY>VALUE or QUANTITY<VALUE on gyro_n, gyro_k, gyro_b, accel_n, accel_k, accel_b "
                  "(largest axis), loss_rate, drift_ppm (absolute); per node; a status event, a log line and a metric; "
                  "repeatable")
      ->take_all();
  add_number_option(command, "--late-ms", s.late_ms, "count a sample as late when it arrives this much after the clock model",
                    {0.0, 60000.0})
      ->capture_default_str();
  add_number_option(command, "--spike-factor", s.spike_factor,
                    "count an outlier when a value jumps away from both neighbours by this many typical steps", {1.0, 1e6})
      ->capture_default_str();
  command.add_flag("--exit-on-hangup", s.exit_on_hangup, "serial/pty: stop when the other side hangs up (default: reconnect)");
  command.add_flag("-q,--quiet", s.quiet, "no live view on a TTY");
  command.add_flag("--force", s.force, "replace an earlier session's files in --log-dir (refused otherwise: runs never mix)");
}

}  // namespace

Command add_host_command(cli::App& app) {
  auto settings = std::make_shared<HostSettings>();
  cli::App* command =
      app.add_subcommand("host",
                         "Receive a vimu IMU from a link: verify every frame and the stream, log durably (EuRoC CSV, candump log, TUM "
                         "trajectory), integrate, and watch the noise online; one status per node");
  add_host_options(*command, *settings);
  return {command, [settings] { return run_host(*settings); }};
}

}  // namespace vimu::tools
