// vimu host: the receiving daemon. Frames from a link are verified (vimu::host::Receiver),
// logged durably (EuRoC imu CSV, the raw frames as a candump -L log, the integrated
// trajectory in TUM format), integrated from a static alignment, and watched online by the
// streaming Allan estimator; a JSON-lines status stream and, at exit, a Kalibr imu.yaml.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <future>
#include <fstream>
#include <iostream>
#include <memory>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <fmt/format.h>

#include "../allan_report.hpp"
#include "../commands.hpp"
#include "../euroc_format.hpp"
#include "../node_options.hpp"
#include "../profile_option.hpp"
#include "metrics_server.hpp"
#include "vimu/drivers/candump_log.hpp"
#include "vimu/drivers/frame_link.hpp"
#include "vimu/drivers/realtime.hpp"
#include "vimu/drivers/serial/serial_link.hpp"
#include "vimu/drivers/socketcan/socketcan_link.hpp"
#include "vimu/firmware/profiles.hpp"
#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/streaming_allan.hpp"
#include "vimu/host/integration/strapdown.hpp"
#include "vimu/host/logging/durable_log.hpp"
#include "vimu/host/receiver.hpp"
#include "vimu/host/signal_checks.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::tools {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct HostSettings {
  std::string link;
  std::string nodes = "0-15";
  std::uint16_t bus_base = protocol::kDefaultBusBaseId;
  std::string profile;  // scales before INFO arrives
  std::string log_dir;
  double sync_s = 1.0;
  std::string status;   // JSON lines: file or "-"
  double refit_s = 10.0;
  std::string method = "rk4";
  double align_s = 1.0;
  double duration_s = 0;  // 0: until the stream ends or a signal
  std::string initial_state;  // EuRoC state CSV: its first row starts the integration (no alignment)
  std::vector<double> initial_pose;  // x y z qw qx qy qz [vx vy vz] from the configuration
  bool plot = false;          // Allan and trajectory PNGs at exit
  int metrics_port = 0;       // Prometheus text exposition on http://BIND:PORT/metrics (0: off)
  std::string metrics_bind = "127.0.0.1";
  std::vector<std::string> alarms;  // e.g. gyro_n>0.02, loss_rate>0.001, drift_ppm>50
  double late_ms = 10;              // a sample this much later than the clock model is late
  double spike_factor = 12;         // outlier: a jump of this many typical steps, both ways
  bool exit_on_hangup = false;
  bool quiet = false;
};

constexpr double kAllanStep = 1.0 / (1 << 24);  // SI units per integer step for the estimator

// What the host keeps per node.
struct NodeState {
  std::unique_ptr<host::logging::DurableLog> imu_csv, trajectory;
  std::vector<host::allan::StreamingAllan> allan = std::vector<host::allan::StreamingAllan>(6);
  std::array<double, 6> first{};
  bool have_first = false;
  std::vector<host::integration::ImuValue> alignment;
  std::int64_t alignment_start_ns = 0;
  std::optional<host::integration::SampledIntegrator> integrator;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  std::uint64_t samples = 0, samples_last_status = 0;
  std::array<host::allan::FitResult, 6> fits{};
  bool fitted = false;
  drivers::realtime::LatenessHistogram excess_latency;  // receive - host time: delay above the minimum
  std::optional<host::SignalChecks> checks;
};

const char* kChannelNames[6] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};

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

// A link to read frames from.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Up to timeout_ms: frames go to `sink` with their receive time. False at the end.
  virtual bool poll(int timeout_ms, const std::function<void(const protocol::CanFrame&, std::int64_t)>& sink) = 0;
  virtual std::string interface_name() const = 0;
  std::uint64_t reconnects = 0, hangups = 0, error_frames = 0, interface_down = 0;
};

class SerialSource final : public FrameSource {
 public:
  SerialSource(std::string path, std::uint32_t baud, bool exit_on_hangup)
      : path_(std::move(path)), baud_(baud), exit_on_hangup_(exit_on_hangup) {
    open();
  }
  bool poll(int timeout_ms, const std::function<void(const protocol::CanFrame&, std::int64_t)>& sink) override {
    if (!reader_) {
      // Reconnect with backoff: 100 ms doubling to 2 s.
      if (drivers::monotonic_ns() < retry_at_ns_) {
        usleep(static_cast<useconds_t>(timeout_ms) * 1000);
        return true;
      }
      try {
        open();
        ++reconnects;
      } catch (const std::exception&) {
        backoff_ns_ = std::min<std::int64_t>(backoff_ns_ * 2, 2'000'000'000);
        retry_at_ns_ = drivers::monotonic_ns() + backoff_ns_;
        return true;
      }
    }
    std::uint8_t bytes[4096];
    const long n = reader_->read(bytes, sizeof bytes, timeout_ms);
    if (n < 0) {
      ++hangups;
      reader_.reset();
      if (exit_on_hangup_) return false;
      retry_at_ns_ = drivers::monotonic_ns() + backoff_ns_;
      return true;
    }
    const std::int64_t now = drivers::realtime_ns();
    protocol::CanFrame frame;
    for (long i = 0; i < n; ++i) {
      if (decoder_.push(bytes[i], frame)) sink(frame, now);
    }
    return true;
  }
  std::string interface_name() const override { return "serial"; }
  protocol::serial::DecoderCounters counters() const { return decoder_.counters(); }

 private:
  void open() {
    reader_ = std::make_unique<drivers::serial::SerialReader>(path_, baud_);
    backoff_ns_ = 100'000'000;
  }
  std::string path_;
  std::uint32_t baud_;
  bool exit_on_hangup_;
  std::unique_ptr<drivers::serial::SerialReader> reader_;
  protocol::serial::Decoder decoder_;
  std::int64_t backoff_ns_ = 100'000'000, retry_at_ns_ = 0;
};

class CanSource final : public FrameSource {
 public:
  CanSource(const std::string& interface, bool fd) : name_(interface) {
    drivers::socketcan::Options options;
    options.interface = interface;
    options.fd = fd;
    link_ = std::make_unique<drivers::socketcan::SocketCanLink>(options);
  }
  bool poll(int timeout_ms, const std::function<void(const protocol::CanFrame&, std::int64_t)>& sink) override {
    drivers::socketcan::Received received;
    auto status = link_->receive(received, timeout_ms);
    while (status == drivers::socketcan::ReceiveStatus::Frame) {
      if (received.error_frame) {
        ++error_frames;
      } else {
        sink(received.frame, received.timestamp_ns != 0 ? received.timestamp_ns : drivers::realtime_ns());
      }
      status = link_->receive(received, 0);
    }
    if (status == drivers::socketcan::ReceiveStatus::InterfaceDown) {
      ++interface_down;
      usleep(static_cast<useconds_t>(timeout_ms) * 1000);
    }
    reconnects = link_->counters().reopened;
    return true;
  }
  std::string interface_name() const override { return name_; }

 private:
  std::string name_;
  std::unique_ptr<drivers::socketcan::SocketCanLink> link_;
};

class CandumpSource final : public FrameSource {
 public:
  explicit CandumpSource(const std::string& path) : path_(path) {
    if (path != "-") {
      file_.open(path);
      if (!file_) throw std::runtime_error("cannot open " + path);
      in_ = &file_;
    }
  }
  bool poll(int, const std::function<void(const protocol::CanFrame&, std::int64_t)>& sink) override {
    std::string line;
    for (int i = 0; i < 4096; ++i) {
      if (!std::getline(*in_, line)) return false;
      ++line_number_;
      drivers::candump::LogLine parsed;
      const auto error = drivers::candump::parse_line(line, parsed);
      if (error == drivers::candump::ParseError::Empty) continue;
      if (error != drivers::candump::ParseError::None) {
        if (in_->eof()) {
          ++torn_lines;  // a torn last line (the writer was killed): skipped, reported
          return false;
        }
        throw std::runtime_error(fmt::format("{}:{}: {}", path_, line_number_, drivers::candump::describe(error)));
      }
      if (interface_.empty()) interface_ = parsed.interface;
      sink(parsed.frame, parsed.has_timestamp ? parsed.timestamp_ns : drivers::realtime_ns());
    }
    return true;
  }
  std::string interface_name() const override { return interface_.empty() ? "vcan0" : interface_; }
  std::uint64_t torn_lines = 0;

 private:
  std::string path_;
  std::ifstream file_;
  std::istream* in_ = &std::cin;
  std::uint64_t line_number_ = 0;
  std::string interface_;
};

std::unique_ptr<FrameSource> open_source(const HostSettings& settings) {
  const std::string& link = settings.link;
  const std::size_t colon = link.find(':');
  const std::string kind = link.substr(0, colon), target = colon == std::string::npos ? "" : link.substr(colon + 1);
  if (target.empty()) throw std::runtime_error("link '" + link + "': use can:IFACE, canfd:IFACE, serial:DEV[@BAUD] or candump:FILE");
  if (kind == "can" || kind == "canfd") return std::make_unique<CanSource>(target, kind == "canfd");
  if (kind == "candump" || kind == "candump-fd") return std::make_unique<CandumpSource>(target);
  if (kind == "serial") {
    const std::size_t at = target.rfind('@');
    std::uint32_t baud = 0;
    if (at != std::string::npos) baud = static_cast<std::uint32_t>(std::stoul(target.substr(at + 1)));
    return std::make_unique<SerialSource>(target.substr(0, at), baud, settings.exit_on_hangup);
  }
  throw std::runtime_error("unknown link '" + link + "' (can:IFACE, canfd:IFACE, serial:DEV[@BAUD], candump:FILE)");
}

// The first data row of an EuRoC state CSV (timestamp, p xyz, q wxyz, v xyz, ...).
host::integration::NavState read_initial_state(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open initial state " + path);
  std::string line;
  std::uint64_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> v;
    const char* p = line.c_str();
    while (*p != '\0') {
      char* end = nullptr;
      const double value = std::strtod(p, &end);
      if (end == p) break;
      v.push_back(value);
      p = end;
      while (*p == ',' || *p == ' ') ++p;
    }
    if (v.size() < 11) throw std::runtime_error(fmt::format("{}:{}: expected an EuRoC state row (t, p, q, v)", path, number));
    host::integration::NavState state;
    state.position_m = {v[1], v[2], v[3]};
    state.orientation = Eigen::Quaterniond(v[4], v[5], v[6], v[7]).normalized();
    state.velocity_m_s = {v[8], v[9], v[10]};
    return state;
  }
  throw std::runtime_error(path + ": no state row");
}

// An alarm: a quantity, a comparison and a threshold ("gyro_n>0.02").
struct Alarm {
  std::string text, quantity;
  bool above = true;
  double threshold = 0;
  bool active = false;
  std::uint64_t raised = 0;
};

Alarm parse_alarm(const std::string& text) {
  static const char* const kQuantities[] = {"gyro_n", "gyro_k", "gyro_b", "accel_n", "accel_k", "accel_b", "loss_rate", "drift_ppm"};
  const std::size_t at = text.find_first_of("<>");
  if (at == std::string::npos || at == 0) throw std::runtime_error("alarm '" + text + "': use QUANTITY>VALUE or QUANTITY<VALUE");
  Alarm alarm;
  alarm.text = text;
  alarm.quantity = text.substr(0, at);
  alarm.above = text[at] == '>';
  if (std::find(std::begin(kQuantities), std::end(kQuantities), alarm.quantity) == std::end(kQuantities)) {
    throw std::runtime_error("alarm '" + text + "': unknown quantity '" + alarm.quantity +
                             "' (gyro_n, gyro_k, gyro_b, accel_n, accel_k, accel_b, loss_rate, drift_ppm)");
  }
  try {
    std::size_t used = 0;
    alarm.threshold = std::stod(text.substr(at + 1), &used);
    if (used != text.size() - at - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw std::runtime_error("alarm '" + text + "': '" + text.substr(at + 1) + "' is not a number");
  }
  return alarm;
}

std::string parameter_json(const host::allan::ParameterEstimate& p) {
  return fmt::format("{{\"estimate\": {:.6g}, \"low\": {:.6g}, \"high\": {:.6g}, \"identified\": {}}}", p.estimate, p.low,
                     p.high, p.identified ? "true" : "false");
}

int run_host(const HostSettings& settings) {
  const std::uint16_t node_mask = parse_node_list(settings.nodes);
  const host::integration::Method method = parse_method(settings.method);
  const std::string log_dir = settings.log_dir.empty() ? default_log_dir() : settings.log_dir;
  std::filesystem::create_directories(log_dir);
  const auto sync_ns = static_cast<std::int64_t>(settings.sync_s * 1e9);
  std::unique_ptr<FrameSource> source = open_source(settings);
  host::logging::DurableLog frames_log(log_dir + "/frames.log", sync_ns);
  std::optional<host::logging::DurableLog> status_file;
  std::FILE* status_stdout = settings.status == "-" ? stdout : nullptr;
  if (!settings.status.empty() && settings.status != "-") status_file.emplace(settings.status, sync_ns);

  std::vector<Alarm> alarms;
  for (const std::string& text : settings.alarms) alarms.push_back(parse_alarm(text));
  std::unique_ptr<MetricsServer> metrics_server;
  if (settings.metrics_port > 0) metrics_server = std::make_unique<MetricsServer>(settings.metrics_bind, settings.metrics_port);

  host::Receiver::Options options;
  options.bus.bus_base = settings.bus_base;
  options.bus.node_mask = node_mask;
  if (!settings.profile.empty()) {
    const firmware::DeviceProfile* profile = firmware::find_profile(settings.profile);
    if (profile == nullptr) throw std::runtime_error("unknown profile '" + settings.profile + "'");
    options.bus.fallback_info = firmware::device_info(*profile, 0);
  }
  // Per node, made when its first sample arrives (the estimators hold ~40 KiB per axis).
  std::array<std::unique_ptr<NodeState>, protocol::kMaxNodes> nodes{};
  const std::int64_t align_ns = static_cast<std::int64_t>(settings.align_s * 1e9);
  const Eigen::Vector3d gravity(0, 0, -host::kStandardGravity_m_s2);
  std::optional<host::integration::NavState> given_initial;
  if (!settings.initial_state.empty()) given_initial = read_initial_state(settings.initial_state);
  if (!settings.initial_pose.empty()) {
    const auto& v = settings.initial_pose;
    if (v.size() != 7 && v.size() != 10) throw std::runtime_error("--initial-pose needs x,y,z,qw,qx,qy,qz[,vx,vy,vz]");
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::fabs(q.norm() - 1) > 1e-3) throw std::runtime_error("--initial-pose: the quaternion is not of unit length");
    host::integration::NavState state;
    state.position_m = {v[0], v[1], v[2]};
    state.orientation = q.normalized();
    if (v.size() == 10) state.velocity_m_s = {v[7], v[8], v[9]};
    given_initial = state;
  }
  host::Receiver receiver(options, [&](const host::ImuSample& s) {
    if (!nodes[s.node]) nodes[s.node] = std::make_unique<NodeState>();
    NodeState& n = *nodes[s.node];
    if (!n.imu_csv) {
      n.imu_csv = std::make_unique<host::logging::DurableLog>(fmt::format("{}/imu{}.csv", log_dir, s.node), sync_ns);
      n.imu_csv->append(kEurocImuHeader);
      n.trajectory = std::make_unique<host::logging::DurableLog>(fmt::format("{}/trajectory{}.tum", log_dir, s.node), sync_ns);
      n.trajectory->append(fmt::format("# timestamp tx ty tz qx qy qz qw ({} from a static alignment over {} s)\n",
                                       host::integration::method_name(method), settings.align_s));
    }
    ++n.samples;
    if (!n.checks) n.checks.emplace(host::SignalChecks::Options{settings.spike_factor, static_cast<std::int64_t>(settings.late_ms * 1e6)});
    n.checks->add(s);
    n.imu_csv->append(euroc_imu_line(s.host_time_ns, s.gyro_rad_s, s.accel_m_s2));
    n.excess_latency.add(s.receive_time_ns - s.host_time_ns);
    const double values[6] = {s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z(),
                              s.accel_m_s2.x(), s.accel_m_s2.y(), s.accel_m_s2.z()};
    if (!n.have_first) {
      n.have_first = true;
      for (int i = 0; i < 6; ++i) n.first[static_cast<std::size_t>(i)] = values[i];
      n.alignment_start_ns = s.sensor_time_ns;
    }
    for (std::size_t i = 0; i < 6; ++i) n.allan[i].push(std::llround((values[i] - n.first[i]) / kAllanStep));
    // Integration: static alignment over the first align_s seconds, then strapdown.
    const host::integration::ImuValue value{s.gyro_rad_s, s.accel_m_s2};
    if (!n.integrator && given_initial) {
      host::integration::NavState initial = *given_initial;
      initial.time_ns = s.host_time_ns;
      n.integrator.emplace(method, gravity);
      n.integrator->reset(initial);
    }
    if (!n.integrator) {
      n.alignment.push_back(value);
      if (s.sensor_time_ns - n.alignment_start_ns >= align_ns) {
        const host::integration::StaticAlignment a = host::integration::align_static(n.alignment);
        n.gyro_bias = a.gyro_bias_rad_s;
        host::integration::NavState initial;
        initial.time_ns = s.host_time_ns;
        initial.orientation = a.orientation;
        n.integrator.emplace(method, gravity);
        n.integrator->reset(initial);
        n.alignment.clear();
      }
      return;
    }
    const host::integration::NavState& state =
        n.integrator->add({s.host_time_ns, {s.gyro_rad_s - n.gyro_bias, s.accel_m_s2}});
    const Eigen::Quaterniond& q = state.orientation;
    n.trajectory->append(fmt::format("{:.9f} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n",
                                     static_cast<double>(state.time_ns) * 1e-9, state.position_m.x(), state.position_m.y(),
                                     state.position_m.z(), q.x(), q.y(), q.z(), q.w()));
  });

  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  const std::string interface = source->interface_name();
  const std::int64_t started = drivers::monotonic_ns();
  std::int64_t next_status = started + 1'000'000'000, next_refit = started + static_cast<std::int64_t>(settings.refit_s * 1e9);
  std::uint64_t frames = 0;
  const bool tty = isatty(STDERR_FILENO) != 0 && !settings.quiet;
  int tty_lines = 0;

  // Noise fits take a good part of a second for six axes: they run on a worker thread from
  // a snapshot of the estimators, so that receiving never waits for them.
  struct FitJob {
    std::size_t node;
    std::array<host::allan::FitResult, 6> fits;
  };
  std::future<std::vector<FitJob>> pending_fits;
  auto take_fits = [&](bool wait) {
    if (!pending_fits.valid()) return;
    if (!wait && pending_fits.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
    for (FitJob& job : pending_fits.get()) {
      nodes[job.node]->fits = std::move(job.fits);
      nodes[job.node]->fitted = true;
    }
  };
  auto refit = [&](bool synchronous) {
    if (pending_fits.valid()) {
      if (!synchronous) return;  // the previous fit is still running
      take_fits(true);
    }
    struct Snapshot {
      std::size_t node;
      double tau0_s;
      std::array<std::vector<host::allan::LevelEstimate>, 6> levels;
      std::array<host::allan::BlockSeries, 6> blocks;
    };
    std::vector<Snapshot> snapshots;
    for (std::size_t node = 0; node < protocol::kMaxNodes; ++node) {
      if (!nodes[node] || nodes[node]->samples < 1000) continue;
      NodeState& n = *nodes[node];
      const auto* info = receiver.decoder().info(static_cast<std::uint8_t>(node));
      Snapshot snapshot{node, 1.0 / (info != nullptr ? info->output_rate_hz : 200.0), {}, {}};
      for (std::size_t c = 0; c < 6; ++c) {
        snapshot.levels[c] = n.allan[c].estimates();
        snapshot.blocks[c] = host::allan::block_series(n.allan[c].block_means(), kAllanStep);
      }
      snapshots.push_back(std::move(snapshot));
    }
    if (snapshots.empty()) return;
    pending_fits = std::async(std::launch::async, [snapshots = std::move(snapshots)] {
      std::vector<FitJob> jobs;
      for (const Snapshot& snapshot : snapshots) {
        FitJob job{snapshot.node, {}};
        for (std::size_t c = 0; c < 6; ++c) {
          job.fits[c] = host::allan::fit_noise_model(snapshot.levels[c], {snapshot.blocks[c]}, snapshot.tau0_s, kAllanStep);
        }
        jobs.push_back(std::move(job));
      }
      return jobs;
    });
    if (synchronous) take_fits(true);
  };
  auto status_line = [&] {
    std::string text;
    for (std::size_t node = 0; node < protocol::kMaxNodes; ++node) {
      if (!nodes[node]) continue;
      NodeState& n = *nodes[node];
      const auto& classic = receiver.decoder().classic_counters(static_cast<std::uint8_t>(node));
      const auto& fd = receiver.decoder().fd_counters(static_cast<std::uint8_t>(node));
      auto total = [&](protocol::FrameVerdict v) { return classic.frames_with(v) + fd.frames_with(v); };
      const host::clock::ClockEstimate clock = receiver.clock_estimate(static_cast<std::uint8_t>(node));
      std::string noise;
      if (n.fitted) {
        for (std::size_t c = 0; c < 6; ++c) {
          const auto& p = n.fits[c].parameters;
          noise += fmt::format("{}\"{}\": {{\"N\": {}, \"K\": {}, \"B\": {}}}", c == 0 ? "" : ", ", kChannelNames[c],
                               parameter_json(p[host::allan::kWhite]), parameter_json(p[host::allan::kRandomWalk]),
                               parameter_json(p[host::allan::kBiasInstability]));
        }
      }
      text += fmt::format(
          "{{\"time_ns\": {}, \"node\": {}, \"samples\": {}, \"rate_hz\": {}, \"lost\": {}, \"incomplete\": {}, "
          "\"corrupted\": {}, \"misrouted\": {}, \"duplicate\": {}, \"stale\": {}, \"reordered\": {}, \"bad_length\": {}, "
          "\"latency_above_minimum_p50_us\": {:.1f}, \"latency_above_minimum_p99_us\": {:.1f}, \"clock_valid\": {}, \"drift_ppm\": {:.3f}, \"reconnects\": {}, "
          "\"hangups\": {}, \"samples_without_scale\": {}, \"repeats\": [{}], \"spikes\": [{}], \"late_episodes\": {}, \"late_samples\": {}, \"noise\": {{{}}}}}\n",
          drivers::realtime_ns(), node, n.samples, n.samples - n.samples_last_status, classic.samples_lost + fd.samples_lost,
          classic.samples_incomplete + fd.samples_incomplete, total(protocol::FrameVerdict::Corrupted),
          total(protocol::FrameVerdict::Misrouted), total(protocol::FrameVerdict::Duplicate), total(protocol::FrameVerdict::Stale),
          total(protocol::FrameVerdict::Reordered), total(protocol::FrameVerdict::BadLength),
          static_cast<double>(n.excess_latency.quantile_ns(0.5)) / 1e3, static_cast<double>(n.excess_latency.quantile_ns(0.99)) / 1e3, clock.valid ? "true" : "false", clock.drift_ppm,
          source->reconnects, source->hangups, receiver.decoder().samples_without_scale(static_cast<std::uint8_t>(node)),
          fmt::join(n.checks->counts().repeats, ", "), fmt::join(n.checks->counts().spikes, ", "),
          n.checks->counts().late_episodes, n.checks->counts().late_samples, noise);
      if (tty) {
        if (tty_lines > 0) fmt::print(stderr, "\x1b[{}A", tty_lines);
        tty_lines = 0;
        auto line = [&](const std::string& s) {
          fmt::print(stderr, "\x1b[2K{}\n", s);
          ++tty_lines;
        };
        line(fmt::format("node {}: {} samples, {} Hz, lost {}, incomplete {}, CRC errors {}, duplicate {}, reordered {}, stale {}",
                         node, n.samples, n.samples - n.samples_last_status, classic.samples_lost + fd.samples_lost,
                         classic.samples_incomplete + fd.samples_incomplete,
                         total(protocol::FrameVerdict::Corrupted) + total(protocol::FrameVerdict::Misrouted),
                         total(protocol::FrameVerdict::Duplicate), total(protocol::FrameVerdict::Reordered),
                         total(protocol::FrameVerdict::Stale)));
        line(fmt::format("  receive latency above minimum p99 {:.0f} us, clock drift {}", 
                         static_cast<double>(n.excess_latency.quantile_ns(0.99)) / 1e3,
                         clock.valid ? fmt::format("{:+.2f} ppm", clock.drift_ppm) : std::string("(estimating)")));
        if (n.fitted) {
          for (std::size_t c = 0; c < 6; ++c) {
            const auto& p = n.fits[c].parameters;
            auto show = [](const host::allan::ParameterEstimate& e) {
              return e.identified ? fmt::format("{:.3g} [{:.3g}, {:.3g}]", e.estimate, e.low, e.high)
                                  : fmt::format("< {:.3g}", e.high);
            };
            line(fmt::format("  {:<8} N {:<32} K {:<32} B {}", kChannelNames[c], show(p[host::allan::kWhite]),
                             show(p[host::allan::kRandomWalk]), show(p[host::allan::kBiasInstability])));
          }
        }
      }
      n.samples_last_status = n.samples;
    }
    // Metrics and alarms from the same numbers.
    std::string metrics;
    auto metric = [&](const std::string& name, const std::string& labels, double value) {
      metrics += fmt::format("{}{{{}}} {:.9g}\n", name, labels, value);
    };
    metrics += "# TYPE vimu_samples_total counter\n# TYPE vimu_frames_rejected_total counter\n";
    for (std::size_t node = 0; node < protocol::kMaxNodes; ++node) {
      if (!nodes[node]) continue;
      NodeState& n = *nodes[node];
      const auto& classic = receiver.decoder().classic_counters(static_cast<std::uint8_t>(node));
      const auto& fd = receiver.decoder().fd_counters(static_cast<std::uint8_t>(node));
      const std::string node_label = fmt::format("node=\"{}\"", node);
      const double lost = static_cast<double>(classic.samples_lost + fd.samples_lost);
      metric("vimu_samples_total", node_label, static_cast<double>(n.samples));
      metric("vimu_samples_lost_total", node_label, lost);
      metric("vimu_samples_incomplete_total", node_label, static_cast<double>(classic.samples_incomplete + fd.samples_incomplete));
      for (std::uint8_t v = 2; v < protocol::kFrameVerdictCount; ++v) {
        const auto verdict = static_cast<protocol::FrameVerdict>(v);
        metric("vimu_frames_rejected_total", fmt::format("{},reason=\"{}\"", node_label, protocol::frame_verdict_name(verdict)),
               static_cast<double>(classic.frames_with(verdict) + fd.frames_with(verdict)));
      }
      const host::clock::ClockEstimate clock = receiver.clock_estimate(static_cast<std::uint8_t>(node));
      if (clock.valid) metric("vimu_clock_drift_ppm", node_label, clock.drift_ppm);
      for (std::size_t c = 0; c < 6; ++c) {
        const std::string axis_label = fmt::format("{},axis=\"{}\"", node_label, kChannelNames[c]);
        metric("vimu_repeated_values_total", axis_label, static_cast<double>(n.checks->counts().repeats[c]));
        metric("vimu_spikes_total", axis_label, static_cast<double>(n.checks->counts().spikes[c]));
      }
      metric("vimu_late_episodes_total", node_label, static_cast<double>(n.checks->counts().late_episodes));
      metric("vimu_receive_latency_above_minimum_p99_seconds", node_label,
             static_cast<double>(n.excess_latency.quantile_ns(0.99)) * 1e-9);
      std::map<std::string, double> quantity;
      quantity["loss_rate"] = n.samples > 0 ? lost / (lost + static_cast<double>(n.samples)) : 0;
      quantity["drift_ppm"] = clock.valid ? std::fabs(clock.drift_ppm) : 0;
      if (n.fitted) {
        const char* terms[3] = {"n", "k", "b"};
        const std::size_t indices[3] = {host::allan::kWhite, host::allan::kRandomWalk, host::allan::kBiasInstability};
        for (std::size_t c = 0; c < 6; ++c) {
          for (int t = 0; t < 3; ++t) {
            const double value = n.fits[c].parameters[indices[t]].estimate;
            metric(std::string("vimu_noise_") + (t == 0 ? "white" : t == 1 ? "random_walk" : "bias_instability"),
                   fmt::format("{},axis=\"{}\"", node_label, kChannelNames[c]), value);
            const std::string key = std::string(c < 3 ? "gyro_" : "accel_") + terms[t];
            quantity[key] = std::max(quantity.count(key) ? quantity[key] : 0.0, value);
          }
        }
      }
      for (Alarm& alarm : alarms) {
        if (quantity.count(alarm.quantity) == 0) continue;
        const double value = quantity[alarm.quantity];
        const bool now_active = alarm.above ? value > alarm.threshold : value < alarm.threshold;
        if (now_active != alarm.active) {
          alarm.active = now_active;
          if (now_active) ++alarm.raised;
          const std::string event = fmt::format(
              "{{\"time_ns\": {}, \"node\": {}, \"event\": \"{}\", \"alarm\": \"{}\", \"value\": {:.6g}, \"threshold\": {:.6g}}}\n",
              drivers::realtime_ns(), node, now_active ? "alarm" : "alarm_cleared", alarm.text, value, alarm.threshold);
          text += event;
          fmt::print(stderr, "vimu host: {} {} (value {:.6g}, threshold {:.6g})\n", now_active ? "ALARM" : "alarm cleared",
                     alarm.text, value, alarm.threshold);
        }
      }
    }
    for (const Alarm& alarm : alarms) {
      metric("vimu_alarm_active", fmt::format("alarm=\"{}\"", alarm.text), alarm.active ? 1 : 0);
      metric("vimu_alarm_raised_total", fmt::format("alarm=\"{}\"", alarm.text), static_cast<double>(alarm.raised));
    }
    if (metrics_server) metrics_server->publish(metrics);
    if (text.empty()) return;
    if (status_file) status_file->append(text);
    if (status_stdout != nullptr) {
      fmt::print(status_stdout, "{}", text);
      std::fflush(status_stdout);
    }
  };
  auto sync_all = [&](std::int64_t now, bool force) {
    frames_log.sync(now, force);
    if (status_file) status_file->sync(now, force);
    for (auto& n : nodes) {
      if (!n) continue;
      n->imu_csv->sync(now, force);
      n->trajectory->sync(now, force);
    }
  };

  std::array<bool, protocol::kMaxNodes> waiting_reported{};
  bool more = true;
  while (more && !g_stop.load()) {
    more = source->poll(100, [&](const protocol::CanFrame& frame, std::int64_t received_ns) {
      ++frames;
      std::string line = drivers::candump::format_line(received_ns, interface, frame);
      line += '\n';
      frames_log.append(line);
      receiver.push(frame, received_ns);
    });
    const std::int64_t now = drivers::monotonic_ns();
    for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
      if (!waiting_reported[node] && receiver.decoder().samples_without_scale(node) > 0) {
        waiting_reported[node] = true;
        fmt::print(stderr, "vimu host: node {}: waiting for its INFO frame to know the scales (samples are counted, not "
                           "decoded, until then; --profile gives scales at once)\n", node);
      }
    }
    sync_all(now, false);
    take_fits(false);
    if (now >= next_status) {
      next_status += 1'000'000'000;
      status_line();
    }
    if (now >= next_refit) {
      next_refit += static_cast<std::int64_t>(settings.refit_s * 1e9);
      refit(false);
    }
    if (settings.duration_s > 0 && now - started >= static_cast<std::int64_t>(settings.duration_s * 1e9)) break;
  }
  receiver.finish();
  refit(true);
  status_line();
  sync_all(drivers::monotonic_ns(), true);
  frames_log.close();
  if (status_file) status_file->close();

  // The final noise report: Kalibr imu.yaml and JSON for every node that sent enough samples.
  for (std::size_t node = 0; node < protocol::kMaxNodes; ++node) {
    if (!nodes[node]) continue;
    NodeState& n = *nodes[node];
    n.imu_csv->close();
    n.trajectory->close();
    const auto& classic = receiver.decoder().classic_counters(static_cast<std::uint8_t>(node));
    const auto& fd = receiver.decoder().fd_counters(static_cast<std::uint8_t>(node));
    const host::clock::ClockEstimate clock = receiver.clock_estimate(static_cast<std::uint8_t>(node));
    fmt::print(stderr, "vimu host: node {}: {} samples ({} lost, {} incomplete); clock drift {}\n", node, n.samples,
               classic.samples_lost + fd.samples_lost, classic.samples_incomplete + fd.samples_incomplete,
               clock.valid ? fmt::format("{:+.2f} ppm", clock.drift_ppm) : std::string("not estimated (under 2 s)"));
    if (!n.fitted) continue;
    SeriesInfo info;
    const auto* device = receiver.decoder().info(static_cast<std::uint8_t>(node));
    info.rate_hz = device != nullptr ? device->output_rate_hz : 200.0;
    info.samples = n.samples;
    std::vector<ChannelReport> reports;
    for (std::size_t c = 0; c < 6; ++c) {
      ChannelReport r;
      r.channel = {kChannelNames[c], c < 3 ? "rad/s" : "m/s^2", c < 3, kAllanStep};
      info.channels.push_back(r.channel);
      r.fit = n.fits[c];
      r.line = host::allan::fixed_slope_line_method(r.fit.taus);
      reports.push_back(std::move(r));
    }
    ReportFiles files;
    files.kalibr = fmt::format("{}/imu{}.yaml", log_dir, node);
    files.json = fmt::format("{}/allan{}.json", log_dir, node);
    if (settings.plot) files.plot = fmt::format("{}/allan{}.png", log_dir, node);
    write_files(info, reports, files);
    if (settings.plot) {
      std::vector<std::string> arguments = {fmt::format("{}/trajectory{}.tum", log_dir, node),
                                            fmt::format("{}/trajectory{}.png", log_dir, node)};
      if (!settings.initial_state.empty()) arguments.push_back(settings.initial_state);
      run_plot_script("trajectory_plot.py", arguments);
    }
  }
  fmt::print(stderr, "vimu host: {} frames; logs in {}/\n", frames, log_dir);
  return kExitOk;
}

}  // namespace

Command add_host_command(CLI::App& app) {
  auto settings = std::make_shared<HostSettings>();
  CLI::App* command = app.add_subcommand(
      "host", "Receive a vimu IMU from a link: verify every frame, log durably (EuRoC CSV, candump log, TUM trajectory), "
              "integrate, and watch the noise online");
  command->add_option("--link", settings->link, "can:IFACE | canfd:IFACE | serial:DEV[@BAUD] (a pty's path too) | candump:FILE (- = stdin)")
      ->required();
  add_nodes_option(*command, settings->nodes, "nodes to receive");
  add_bus_base_option(*command, settings->bus_base);
  add_profile_option(*command, settings->profile, "scales to use until a node's INFO frame arrives");
  command->add_option("--log-dir", settings->log_dir, "where the logs go (default: a new vimu-host-DATE-TIME folder here)");
  command->add_option("--sync", settings->sync_s, "seconds between fsyncs of the logs (at most this much is lost on a crash)")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  command->add_option("--status", settings->status, "JSON-lines status stream, once a second: a file, or - for stdout");
  command->add_option("--refit", settings->refit_s, "seconds between noise fits")->check(CLI::Range(1.0, 3600.0))->capture_default_str();
  command->add_option("--method", settings->method, "integration: euler | midpoint | rk4")->capture_default_str();
  command->add_option("--align", settings->align_s, "seconds of static alignment before integrating")->capture_default_str();
  command->add_option("--duration", settings->duration_s, "stop after this many seconds (0: at the end of the stream or a signal)")
      ->capture_default_str();
  command->add_option("--initial-state", settings->initial_state,
                      "EuRoC state CSV (e.g. vimu emulate --truth): its first row starts the integration instead of a static alignment")
      ->check(CLI::ExistingFile);
  command->add_option("--initial-pose", settings->initial_pose,
                      "x,y,z,qw,qx,qy,qz[,vx,vy,vz] (world frame, m, unit quaternion body to world, m/s): start the integration "
                      "here instead of a static alignment")
      ->delimiter(',')
      ->excludes("--initial-state");
  command->add_flag("--plot", settings->plot, "at exit, draw allanN.png and trajectoryN.png (against --initial-state's truth)");
  command->add_option("--metrics", settings->metrics_port, "serve Prometheus metrics at http://127.0.0.1:PORT/metrics (0: off)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  command->add_option("--metrics-bind", settings->metrics_bind, "address for --metrics (default loopback only)")
      ->capture_default_str();
  command->add_option("--alarm", settings->alarms,
                      "alarm: QUANTITY>VALUE or QUANTITY<VALUE on gyro_n, gyro_k, gyro_b, accel_n, accel_k, accel_b "
                      "(largest axis), loss_rate, drift_ppm (absolute); a status event, a log line and a metric; repeatable")
      ->take_all();
  command->add_option("--late-ms", settings->late_ms, "count a sample as late when it arrives this much after the clock model")
      ->capture_default_str();
  command->add_option("--spike-factor", settings->spike_factor,
                      "count an outlier when a value jumps away from both neighbours by this many typical steps")
      ->capture_default_str();
  command->add_flag("--exit-on-hangup", settings->exit_on_hangup, "serial/pty: stop when the other side hangs up (default: reconnect)");
  command->add_flag("-q,--quiet", settings->quiet, "no live view on a TTY");
  return {command, [settings] { return run_host(*settings); }};
}

}  // namespace vimu::tools
