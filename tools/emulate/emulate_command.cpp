// vimu emulate: the firmware core on a real link, in real time (default) or as fast as the
// link takes. Sample k is due at t0 + k / rate on CLOCK_MONOTONIC; the frames depend only on
// the seed and the configuration (INFO frames too are scheduled by sample count), never on
// the link or on OS timing.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "../commands.hpp"
#include "../euroc_format.hpp"
#include "../fixed_point_convert.hpp"
#include "../profile_option.hpp"
#include "profile/profile_choice.hpp"
#include "emulate_settings.hpp"
#include "fault_injector.hpp"
#include "vimu/drivers/candump_writer.hpp"
#include "vimu/drivers/gpio/gpiod_lines.hpp"
#include "vimu/drivers/gpio/sync_signals.hpp"
#include "vimu/drivers/realtime.hpp"
#include "vimu/drivers/serial/serial_link.hpp"
#include "vimu/drivers/socketcan/socketcan_link.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/protocol/bus_load.hpp"
#include "vimu/protocol/ids.hpp"

namespace vimu::tools {
namespace {

using drivers::LinkKind;
using drivers::LinkSpec;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }


// Noise-free ground truth as an EuRoC state CSV (state_groundtruth_estimate0/data.csv).
class TruthWriter {
 public:
  // `gravity_m_s2`: the emulated world's, written as a comment (0: unknown, as with a feed).
  TruthWriter(const std::string& path, double gravity_m_s2) : file_(path) {
    file_.write(kEurocStateHeader);
    if (gravity_m_s2 > 0) file_.write(fmt::format("{}{:.9g}\n", host::trajectory::kGravityComment, gravity_m_s2));
  }
  void write(const firmware::StepOutput& out) {
    const firmware::TruthSample& t = out.truth;
    GroundTruthRow row;
    row.time_ns = t.time_ns;
    row.orientation = truth_orientation(t);
    if (t.has_pose) {
      row.position_m = from_q32(t.position_m);
      row.velocity_m_s = from_q32(t.velocity_m_s);
    }
    row.gyro_bias_rad_s = from_q32(out.gyro_bias.total);
    row.accel_bias_m_s2 = from_q32(out.accel_bias.total);
    file_.write(euroc_state_line(row));
  }
  void close() { file_.close(); }

 private:
  CheckedFile file_;
};

// A truth feed from an EuRoC imu0-format CSV (timestamp ns, body rate rad/s, specific force
// m/s^2): the emulator adds its errors to these ideal values, one line per tick.
class FeedReader {
 public:
  FeedReader(const std::string& path, std::uint32_t rate_hz) : path_(path), in_(path), period_ns_(1e9 / rate_hz) {
    if (!in_) throw std::runtime_error("cannot open motion feed " + path);
  }
  // False at the end of the file.
  bool next(firmware::TruthSample& out) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_number_;
      if (line.empty() || line[0] == '#') continue;
      double values[7];
      const char* p = line.c_str();
      for (int i = 0; i < 7; ++i) {
        char* end = nullptr;
        values[i] = std::strtod(p, &end);
        if (end == p || !std::isfinite(values[i])) throw error(fmt::format("field {} is not a finite number", i + 1));
        p = end;
        while (*p == ' ' || *p == '\t') ++p;
        if (i < 6) {
          if (*p != ',') throw error("expected 7 comma-separated fields (EuRoC imu0: timestamp ns, w xyz, a xyz)");
          ++p;
        }
      }
      const auto time_ns = static_cast<std::int64_t>(values[0]);
      if (have_last_) {
        const double step = static_cast<double>(time_ns - last_ns_);
        if (std::fabs(step - period_ns_) > 0.01 * period_ns_) {
          throw error(fmt::format("timestamp step {:.0f} ns does not match --rate ({:.0f} ns)", step, period_ns_));
        }
      }
      have_last_ = true;
      last_ns_ = time_ns;
      out = firmware::TruthSample{};
      out.time_ns = time_ns;
      for (int i = 0; i < 3; ++i) {
        out.gyro_rad_s[static_cast<std::size_t>(i)] = to_q32(values[1 + i]);
        out.specific_force_m_s2[static_cast<std::size_t>(i)] = to_q32(values[4 + i]);
      }
      return true;
    }
    return false;
  }

 private:
  std::runtime_error error(const std::string& what) const {
    return std::runtime_error(fmt::format("{}:{}: {}", path_, line_number_, what));
  }
  std::string path_;
  std::ifstream in_;
  double period_ns_;
  std::uint64_t line_number_ = 0;
  bool have_last_ = false;
  std::int64_t last_ns_ = 0;
};

struct OpenLink {
  std::unique_ptr<drivers::FrameLink> link;
  drivers::serial::SerialLink* serial = nullptr;  // when the link is serial/pty
  drivers::candump::LogWriter* log = nullptr;     // when the link is a candump log
  firmware::Encoding encoding = firmware::Encoding::Classic;
};

OpenLink open_link(const LinkSpec& spec, const EmulateSettings& settings) {
  OpenLink open;
  switch (spec.kind) {
    case LinkKind::Can:
    case LinkKind::CanFd: {
      drivers::socketcan::Options options;
      options.interface = spec.target;
      options.fd = spec.kind == LinkKind::CanFd;
      options.error_frames = false;
      open.link = std::make_unique<drivers::socketcan::SocketCanLink>(options);
      open.encoding = options.fd ? firmware::Encoding::Fd : firmware::Encoding::Classic;
      break;
    }
    case LinkKind::Serial: {
      auto link = std::make_unique<drivers::serial::SerialLink>(drivers::serial::SerialLink::open_tty(spec.target, spec.baud));
      open.serial = link.get();
      open.link = std::move(link);
      open.encoding = firmware::Encoding::Fd;
      break;
    }
    case LinkKind::Pty: {
      auto link = std::make_unique<drivers::serial::SerialLink>(drivers::serial::SerialLink::open_pty());
      open.serial = link.get();
      open.link = std::move(link);
      open.encoding = firmware::Encoding::Fd;
      break;
    }
    case LinkKind::Candump:
    case LinkKind::CandumpFd: {
      auto link = std::make_unique<drivers::candump::LogWriter>(spec.target, settings.log_interface);
      open.log = link.get();
      open.link = std::move(link);
      open.encoding = spec.kind == LinkKind::CandumpFd ? firmware::Encoding::Fd : firmware::Encoding::Classic;
      break;
    }
  }
  return open;
}

// Refuses what the link cannot carry (worst-case bit stuffing on CAN).
void check_capacity(const LinkSpec& spec, const EmulateSettings& settings) {
  using namespace protocol::bus_load;
  std::uint64_t load_ppm = 0;
  std::string what;
  if (spec.kind == LinkKind::Can || (spec.kind == LinkKind::Candump && settings.bitrate > 0)) {
    load_ppm = classic_load_ppm(settings.rate_hz, settings.bitrate, Stuffing::WorstCase);
    what = fmt::format("classic CAN at {} bit/s", settings.bitrate);
  } else if (spec.kind == LinkKind::CanFd || (spec.kind == LinkKind::CandumpFd && settings.bitrate > 0)) {
    load_ppm = fd_load_ppm(settings.rate_hz, settings.bitrate, settings.data_bitrate, Stuffing::WorstCase);
    what = fmt::format("CAN FD at {}/{} bit/s", settings.bitrate, settings.data_bitrate);
  } else if (spec.kind == LinkKind::Serial && spec.baud > 0) {
    load_ppm = serial_load_ppm(settings.rate_hz, spec.baud);
    what = fmt::format("serial at {} baud", spec.baud);
  }
  if (load_ppm > 1000000) {
    throw std::runtime_error(fmt::format("{} cannot carry {} Hz: it would need {:.1f} % of the link (worst case)", what,
                                         settings.rate_hz, static_cast<double>(load_ppm) / 1e4));
  }
  if (load_ppm > 700000) {
    fmt::print(stderr, "vimu emulate: warning: {} at {} Hz uses {:.1f} % of the link (worst case)\n", what,
               settings.rate_hz, static_cast<double>(load_ppm) / 1e4);
  }
}

std::string lateness_json(const drivers::realtime::LatenessHistogram& h) {
  return fmt::format("{{\"ticks\": {}, \"p50_us\": {:.1f}, \"p99_us\": {:.1f}, \"p999_us\": {:.1f}, \"max_us\": {:.1f}}}",
                     h.count(), static_cast<double>(h.quantile_ns(0.5)) / 1e3, static_cast<double>(h.quantile_ns(0.99)) / 1e3,
                     static_cast<double>(h.quantile_ns(0.999)) / 1e3, static_cast<double>(h.max_ns()) / 1e3);
}

}  // namespace

int run_emulate(EmulateSettings settings) {
  const LinkSpec spec = drivers::parse_link(settings.link);
  const ChosenProfile chosen = choose_profile(settings.profile, settings.profile_file);
  if (settings.rate_hz == 0) settings.rate_hz = chosen.config.rate_hz;
  if (settings.rate_hz > 10000) throw std::runtime_error(fmt::format("rate {} Hz is above the emulator's 10 kHz limit", settings.rate_hz));
  check_capacity(spec, settings);
  std::vector<FaultSpec> faults;
  for (const std::string& text : settings.inject) faults.push_back(parse_fault(text));

  firmware::ImuConfig config = chosen.config;
  config.rate_hz = static_cast<std::uint16_t>(settings.rate_hz);
  config.node = settings.node;
  config.seed = settings.seed;
  config.enabled_terms = settings.enabled_terms;
  if (!(std::fabs(settings.clock_drift_ppm) <= 1000)) throw std::runtime_error("--clock-drift-ppm must be within +-1000");
  config.clock_drift_ppm = to_q32(settings.clock_drift_ppm);
  std::optional<FeedReader> feed;
  if (settings.motion == "static") {
    config.motion = firmware::MotionKind::Static;
  } else if (settings.motion == "course") {
    config.motion = firmware::MotionKind::Course;
  } else if (settings.motion.rfind("feed:", 0) == 0) {
    config.motion = firmware::MotionKind::Feed;
    feed.emplace(settings.motion.substr(5), settings.rate_hz);
  } else {
    throw std::runtime_error("unknown motion '" + settings.motion + "' (static, course, feed:FILE)");
  }
  OpenLink open = open_link(spec, settings);
  config.encoding = open.encoding;
  firmware::ImuEmulator imu;
  if (const auto error = imu.configure(config); error != firmware::ConfigError::None) {
    throw std::runtime_error(std::string("bad configuration: ") + imu.error_detail());
  }
  std::optional<TruthWriter> truth;
  if (!settings.truth.empty()) {
    const double gravity = config.motion == firmware::MotionKind::Course   ? from_q32(firmware::kCourseGravity_m_s2)
                           : config.motion == firmware::MotionKind::Static ? from_q32(config.gravity_m_s2)
                                                                           : 0.0;
    truth.emplace(settings.truth, gravity);
  }

  // GPIO sync lines (libgpiod); opened before the loop so that a missing chip stops here.
  std::unique_ptr<drivers::gpio::GpiodChip> chip;
  std::unique_ptr<drivers::gpio::OutputLine> data_ready_line, camera_line;
  std::unique_ptr<drivers::gpio::InputLine> sync_in_line;
  drivers::gpio::PulseSpec data_ready_spec{8000, 1}, camera_spec{100000, 1};
  const bool any_gpio = !settings.data_ready.empty() || !settings.camera_trigger.empty() || !settings.sync_in.empty();
  if (any_gpio) {
    if (settings.gpio_chip.empty()) throw std::runtime_error("--data-ready, --camera-trigger and --sync-in need --gpio-chip");
    // Specs first, so that a typo is reported before the chip is opened.
    std::vector<double> ready, camera, sync;
    if (!settings.data_ready.empty()) ready = parse_line_spec("--data-ready", settings.data_ready, 2);
    if (!settings.camera_trigger.empty()) {
      camera = parse_line_spec("--camera-trigger", settings.camera_trigger, 3);
      if (camera.size() < 2 || camera[1] < 1) throw std::runtime_error("--camera-trigger needs OFFSET:DIVIDER (divider >= 1)");
    }
    if (!settings.sync_in.empty()) sync = parse_line_spec("--sync-in", settings.sync_in, 1);
    if (ready.size() > 1) data_ready_spec.width_ns = static_cast<std::int64_t>(ready[1] * 1000);
    if (camera.size() > 1) camera_spec.divider = static_cast<std::uint32_t>(camera[1]);
    if (camera.size() > 2) camera_spec.width_ns = static_cast<std::int64_t>(camera[2] * 1000);
    const std::int64_t period = 1000000000 / settings.rate_hz;
    if (data_ready_spec.width_ns >= period || camera_spec.width_ns >= period) {
      throw std::runtime_error("a GPIO pulse width must be shorter than the sample period");
    }
    chip = std::make_unique<drivers::gpio::GpiodChip>(settings.gpio_chip);
    if (!ready.empty()) data_ready_line = chip->request_output(static_cast<unsigned>(ready[0]), "vimu data-ready");
    if (!camera.empty()) camera_line = chip->request_output(static_cast<unsigned>(camera[0]), "vimu camera-trigger");
    if (!sync.empty()) sync_in_line = chip->request_rising_edges(static_cast<unsigned>(sync[0]), "vimu sync-in");
  }
  std::optional<std::ofstream> sync_log;
  if (!settings.sync_log.empty()) {
    sync_log.emplace(settings.sync_log);
    if (!*sync_log) throw std::runtime_error("cannot create " + settings.sync_log);
    *sync_log << "edge_monotonic_ns,sample,late\n";
  }

  std::vector<std::string> notes;
  if (settings.realtime) drivers::realtime::minimize_timer_slack();
  if (settings.realtime && settings.priority > 0) notes.push_back(drivers::realtime::request_fifo_priority(settings.priority));
  if (settings.realtime && settings.lock_memory) notes.push_back(drivers::realtime::lock_memory());
  for (const auto& note : notes) fmt::print(stderr, "vimu emulate: {}\n", note);

  if (open.serial != nullptr && !open.serial->slave_path().empty()) {
    fmt::print("pty {}\n", open.serial->slave_path());
    std::fflush(stdout);
    if (settings.wait_reader_s > 0) {
      const std::int64_t give_up = drivers::monotonic_ns() + static_cast<std::int64_t>(settings.wait_reader_s * 1e9);
      while (!open.serial->peer_connected() && !g_stop.load()) {
        if (drivers::monotonic_ns() > give_up) {
          throw std::runtime_error(fmt::format("no reader opened {} within {} s (--wait-reader)", open.serial->slave_path(),
                                               settings.wait_reader_s));
        }
        usleep(5000);
      }
    }
  }

  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  FaultInjector injector(faults, settings.seed, open.encoding, config.bus_base, config.node);
  const std::uint64_t total = settings.count > 0 ? settings.count
                                                 : static_cast<std::uint64_t>(std::llround(settings.duration_s * settings.rate_hz));
  const std::int64_t period_ns = 1000000000 / settings.rate_hz;
  drivers::realtime::TickClock clock(settings.rate_hz, drivers::monotonic_ns() + 2 * period_ns,
                                     static_cast<std::int64_t>(settings.spin_us * 1000));
  const std::int64_t realtime_offset = drivers::realtime_ns() - drivers::monotonic_ns();
  drivers::realtime::LatenessHistogram lateness;
  std::uint64_t caught_up = 0, sent_samples = 0, feed_end = 0;
  const bool tty = isatty(STDERR_FILENO) != 0;
  std::int64_t next_status_ns = drivers::monotonic_ns() + 1000000000;
  firmware::StepOutput out;
  TickFrames tick;
  const std::int64_t started_ns = drivers::monotonic_ns();
  drivers::gpio::SyncSignals signals(data_ready_line.get(), data_ready_spec, camera_line.get(), camera_spec,
                                     sync_in_line.get(), settings.rate_hz, clock.due_ns(0));

  auto send_tick = [&](const TickFrames& frames, std::uint64_t k) {
    if (frames.delay_ns > 0) {
      const timespec pause{static_cast<time_t>(frames.delay_ns / 1000000000), static_cast<long>(frames.delay_ns % 1000000000)};
      clock_nanosleep(CLOCK_MONOTONIC, 0, &pause, nullptr);
    }
    // Real time: the budget is the next tick's due time; fast: wait for the link up to 5 s.
    const std::int64_t deadline = settings.realtime ? std::max(clock.due_ns(k + 1), drivers::monotonic_ns() + 200000)
                                                    : drivers::monotonic_ns() + 5000000000LL;
    const std::int64_t stamp = settings.realtime ? drivers::realtime_ns() : realtime_offset + clock.due_ns(k);
    for (std::size_t i = 0; i < frames.count; ++i) open.link->send(frames.frames[i], stamp, deadline);
  };

  std::uint64_t k = 0;
  for (; k < total && !g_stop.load(); ++k) {
    if (settings.realtime) {
      const std::int64_t late = clock.wait_for(k);
      lateness.add(late);
      if (late >= period_ns) ++caught_up;
    }
    firmware::TruthSample fed{};
    const firmware::TruthSample* fed_pointer = nullptr;
    if (feed) {
      if (!feed->next(fed)) {
        feed_end = k;
        break;
      }
      fed_pointer = &fed;
    }
    drivers::gpio::SyncMark mark;
    if (signals.take_sync_flag(k, mark)) {
      imu.mark_sync_in();
      if (sync_log) *sync_log << mark.edge_ns << ',' << k << ',' << (mark.late ? 1 : 0) << '\n';
    }
    imu.step(out, fed_pointer);
    injector.apply(k, out, tick);
    send_tick(tick, k);
    signals.pulse(k);
    ++sent_samples;
    if (truth) truth->write(out);
    if (tty && drivers::monotonic_ns() >= next_status_ns) {
      next_status_ns += 1000000000;
      fmt::print(stderr, "\r{} samples, {} frames, {} dropped, lateness p99 {:.0f} us   ", sent_samples,
                 open.link->counters().frames_sent, open.link->counters().frames_dropped,
                 static_cast<double>(lateness.quantile_ns(0.99)) / 1e3);
    }
  }
  injector.drain(tick);
  send_tick(tick, k);
  const bool flushed = open.link->flush(drivers::monotonic_ns() + 5000000000LL);
  if (open.log != nullptr) open.log->close();
  if (truth) truth->close();
  const double wall_s = static_cast<double>(drivers::monotonic_ns() - started_ns) / 1e9;
  if (tty) fmt::print(stderr, "\n");

  const drivers::LinkCounters& c = open.link->counters();
  fmt::print(stderr, "vimu emulate: {} samples at {} Hz on {} in {:.2f} s ({}): {} frames sent, {} dropped{}\n", sent_samples,
             settings.rate_hz, open.link->describe(), wall_s, settings.realtime ? "real time" : "fast", c.frames_sent,
             c.frames_dropped, flushed ? "" : ", output not drained at exit");
  if (c.busy_retries + c.interface_down + c.reopened > 0) {
    fmt::print(stderr, "vimu emulate: link busy {} times, down {} sends, reopened {} times\n", c.busy_retries,
               c.interface_down, c.reopened);
  }
  if (settings.realtime && lateness.count() > 0) {
    fmt::print(stderr, "vimu emulate: tick lateness p50 {:.1f} us, p99 {:.1f} us, p99.9 {:.1f} us, max {:.1f} us; {} ticks caught up\n",
               static_cast<double>(lateness.quantile_ns(0.5)) / 1e3, static_cast<double>(lateness.quantile_ns(0.99)) / 1e3,
               static_cast<double>(lateness.quantile_ns(0.999)) / 1e3, static_cast<double>(lateness.max_ns()) / 1e3, caught_up);
  }
  std::string injected;
  for (std::size_t kind = 0; kind < kFaultKinds; ++kind) {
    if (!injected.empty()) injected += ", ";
    injected += fmt::format("\"{}\": {{\"events\": {}, \"samples\": {}}}", fault_kind_name(static_cast<FaultKind>(kind)),
                            injector.counts().events[kind], injector.counts().samples[kind]);
    if (injector.counts().events[kind] > 0) {
      fmt::print(stderr, "vimu emulate: injected {} {} ({} samples)\n", injector.counts().events[kind],
                 fault_kind_name(static_cast<FaultKind>(kind)), injector.counts().samples[kind]);
    }
  }
  if (any_gpio) {
    const auto& g = signals.counters();
    fmt::print(stderr, "vimu emulate: GPIO ({} via libgpiod {}): {} data-ready pulses, {} camera triggers, {} sync-in edges "
               "({} flagged in the nearest sample, {} in the next)\n", settings.gpio_chip, drivers::gpio::libgpiod_api(),
               g.data_ready_pulses, g.camera_triggers, g.sync_edges, g.sync_flagged_nearest, g.sync_flagged_late);
  }
  if (sync_log) {
    sync_log->close();
    if (!*sync_log) throw std::runtime_error("cannot write " + settings.sync_log);
  }
  if (feed && feed_end > 0) fmt::print(stderr, "vimu emulate: motion feed ended after {} samples\n", feed_end);
  if (!settings.report_json.empty()) {
    std::ofstream report(settings.report_json);
    report << fmt::format(
        "{{\"samples\": {}, \"rate_hz\": {}, \"start_realtime_ns\": {}, \"link\": \"{}\", \"mode\": \"{}\", \"wall_s\": {:.3f}, \"frames_sent\": {}, "
        "\"frames_dropped\": {}, \"busy_retries\": {}, \"interface_down\": {}, \"reopened\": {}, \"drained\": {}, "
        "\"lateness\": {}, \"caught_up\": {}, \"feed_underruns\": {}, \"injected\": {{{}}}}}\n",
        sent_samples, settings.rate_hz, realtime_offset + clock.due_ns(0), open.link->describe(), settings.realtime ? "realtime" : "fast", wall_s, c.frames_sent,
        c.frames_dropped, c.busy_retries, c.interface_down, c.reopened, flushed ? "true" : "false", lateness_json(lateness),
        caught_up, imu.feed_underruns(), injected);
    if (!report) throw std::runtime_error("cannot write " + settings.report_json);
  }
  return c.frames_dropped > 0 && settings.fail_on_drop ? kExitFailure : kExitOk;
}

Command add_emulate_command(CLI::App& app) {
  auto cli = std::make_shared<EmulateSettings>();
  auto config_path = std::make_shared<std::string>();
  CLI::App* command = app.add_subcommand(
      "emulate",
      "Run the emulated IMU on a link in real time (or --fast): SocketCAN, serial, a pty, or a candump -L log");
  command->add_option("--config", *config_path, "YAML file with the same settings (keys as the long options, '-' as '_'); flags override it")
      ->check(CLI::ExistingFile);
  command->add_option("--link", cli->link,
                      "can:IFACE | canfd:IFACE | serial:DEV[@BAUD] | pty | candump:FILE | candump-fd:FILE (- = stdout)")
      ->capture_default_str();
  CLI::Option* profile_option = add_profile_option(*command, cli->profile, "device profile")->capture_default_str();
  add_profile_file_option(*command, cli->profile_file, profile_option);
  command->add_option("--rate", cli->rate_hz, "sample rate in Hz (default: the profile's)");
  command->add_option("--node", cli->node, "node id 0-15")->check(CLI::Range(0, 15))->capture_default_str();
  command->add_option("--seed", cli->seed, "random seed (same seed and settings: same frames)")->capture_default_str();
  command->add_option("--clock-drift-ppm", cli->clock_drift_ppm, "the sensor clock runs fast by this many ppm (sensor time stamps)")
      ->capture_default_str();
  command->add_option("--motion", cli->motion, "static | course | feed:FILE (EuRoC imu0 CSV of ideal rates and forces)")
      ->capture_default_str();
  command->add_option("--duration", cli->duration_s, "seconds to emulate")->capture_default_str();
  command->add_option("--count", cli->count, "samples to emulate (overrides --duration)");
  command->add_option("--truth", cli->truth, "write the noise-free ground truth as an EuRoC state CSV");
  command->add_flag("--realtime,!--fast", cli->realtime, "real time (default) or as fast as the link takes");
  command->add_option("--inject", cli->inject,
                      "fault: drop|corrupt|duplicate|reorder|delay|stuck|outlier|frozen with rate=P, every=N or at=K1;K2 "
                      "(and axis=, length=, size=, ms=, bits=); repeatable")
      ->take_all();
  command->add_option("--priority", cli->priority, "SCHED_FIFO priority when permitted (0: normal scheduling)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  command->add_flag("--mlock", cli->lock_memory, "lock memory (mlockall) when permitted");
  command->add_option("--bitrate", cli->bitrate, "CAN (nominal) bit rate, for the load check")->capture_default_str();
  command->add_option("--data-bitrate", cli->data_bitrate, "CAN FD data bit rate, for the load check")->capture_default_str();
  command->add_option("--log-interface", cli->log_interface, "interface name written in candump logs")->capture_default_str();
  command->add_option("--wait-reader", cli->wait_reader_s, "pty: wait this many seconds for a reader to open it (0: don't)")
      ->capture_default_str();
  command->add_option("--gpio-chip", cli->gpio_chip, "GPIO chip for the sync lines (e.g. gpiochip0)");
  command->add_option("--data-ready", cli->data_ready, "data-ready output: LINE[:WIDTH_US] (default 8 us), a pulse per sample");
  command->add_option("--camera-trigger", cli->camera_trigger,
                      "camera-trigger output: LINE:DIVIDER[:WIDTH_US] (default 100 us), a pulse every DIVIDER samples");
  command->add_option("--sync-in", cli->sync_in, "sync-in input LINE: rising edges flag the nearest sample (status bit)");
  command->add_option("--sync-log", cli->sync_log, "write each sync-in edge and the sample that carries it (CSV)");
  command->add_option("--spin-us", cli->spin_us,
                      "real time: sleep until this many us before each tick, then poll the clock (0: sleep only)")
      ->check(CLI::Range(0.0, 5000.0))
      ->capture_default_str();
  command->add_option("--report-json", cli->report_json, "write counts, lateness and injected faults as JSON here");
  command->add_flag("--fail-on-drop", cli->fail_on_drop, "exit 1 if any frame was dropped");
  return {command, [command, cli, config_path] {
            EmulateSettings settings;
            if (!config_path->empty()) settings = load_emulate_settings(*config_path);
            apply_given_options(*command, *cli, settings);
            return run_emulate(settings);
          }};
}

}  // namespace vimu::tools
