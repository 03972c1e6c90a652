#include "vimu/boards/linux/linux_board.hpp"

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
#include <nlohmann/json.hpp>

#include "vimu/drivers/candump_writer.hpp"
#include "vimu/drivers/gpio/gpiod_lines.hpp"
#include "vimu/drivers/gpio/sync_signals.hpp"
#include "vimu/drivers/text_file.hpp"
#include "vimu/drivers/realtime.hpp"
#include "vimu/drivers/serial/serial_link.hpp"
#include "vimu/drivers/socketcan/socketcan_link.hpp"
#include "vimu/protocol/bus_load.hpp"

namespace vimu::boards::linux_board {
namespace {

using drivers::LinkKind;
using drivers::LinkSpec;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct OpenLink {
  std::unique_ptr<drivers::FrameLink> link;
  drivers::serial::SerialLink* serial = nullptr;  // when the link is serial/pty
  drivers::candump::LogWriter* log = nullptr;     // when the link is a candump log
  firmware::Encoding encoding = firmware::Encoding::Classic;
};

OpenLink open_link(const LinkSpec& spec, const RunSettings& settings) {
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
      auto link = std::make_unique<drivers::serial::SerialLink>(drivers::serial::SerialLink::open_pty(spec.target));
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
void check_capacity(const LinkSpec& spec, const RunSettings& settings, std::uint32_t rate_hz) {
  using namespace protocol::bus_load;
  std::uint64_t load_ppm = 0;
  std::string what;
  if (spec.kind == LinkKind::Can || (spec.kind == LinkKind::Candump && settings.bitrate > 0)) {
    load_ppm = classic_load_ppm(rate_hz, settings.bitrate, Stuffing::WorstCase);
    what = fmt::format("classic CAN at {} bit/s", settings.bitrate);
  } else if (spec.kind == LinkKind::CanFd || (spec.kind == LinkKind::CandumpFd && settings.bitrate > 0)) {
    load_ppm = fd_load_ppm(rate_hz, settings.bitrate, settings.data_bitrate, Stuffing::WorstCase);
    what = fmt::format("CAN FD at {}/{} bit/s", settings.bitrate, settings.data_bitrate);
  } else if (spec.kind == LinkKind::Serial && spec.baud > 0) {
    load_ppm = serial_load_ppm(rate_hz, spec.baud);
    what = fmt::format("serial at {} baud", spec.baud);
  }
  if (load_ppm > 1000000) {
    throw std::runtime_error(fmt::format("{} cannot carry {} Hz: it would need {:.1f} % of the link (worst case)", what, rate_hz,
                                         static_cast<double>(load_ppm) / 1e4));
  }
  if (load_ppm > 700000) {
    fmt::print(stderr, "vimu emulate: warning: {} at {} Hz uses {:.1f} % of the link (worst case)\n", what, rate_hz,
               static_cast<double>(load_ppm) / 1e4);
  }
}

nlohmann::ordered_json lateness_json(const drivers::realtime::LatenessHistogram& h) {
  auto us = [](std::int64_t ns) { return std::round(static_cast<double>(ns) / 100.0) / 10.0; };  // 0.1 us
  return {{"ticks", h.count()},
          {"p50_us", us(h.quantile_ns(0.5))},
          {"p99_us", us(h.quantile_ns(0.99))},
          {"p999_us", us(h.quantile_ns(0.999))},
          {"max_us", us(h.max_ns())}};
}

// The GPIO sync lines (libgpiod), opened before the loop so that a missing chip stops here.
struct SyncLines {
  std::unique_ptr<drivers::gpio::GpiodChip> chip;
  std::unique_ptr<drivers::gpio::OutputLine> data_ready, camera;
  std::unique_ptr<drivers::gpio::InputLine> sync_in;
  drivers::gpio::PulseSpec data_ready_spec, camera_spec;
  bool any = false;
};

SyncLines open_sync_lines(const GpioSettings& gpio, std::uint32_t rate_hz) {
  SyncLines lines;
  lines.data_ready_spec = {gpio.data_ready_width_ns, 1};
  lines.camera_spec = {gpio.camera_width_ns, gpio.camera_divider};
  lines.any = gpio.data_ready || gpio.camera_trigger || gpio.sync_in;
  if (!lines.any) return lines;
  const std::int64_t period = 1000000000 / rate_hz;
  if (lines.data_ready_spec.width_ns >= period || lines.camera_spec.width_ns >= period) {
    throw std::runtime_error("a GPIO pulse width must be shorter than the sample period");
  }
  lines.chip = std::make_unique<drivers::gpio::GpiodChip>(gpio.chip);
  if (gpio.data_ready) lines.data_ready = lines.chip->request_output(gpio.data_ready_line, "vimu data-ready");
  if (gpio.camera_trigger) lines.camera = lines.chip->request_output(gpio.camera_line, "vimu camera-trigger");
  if (gpio.sync_in) lines.sync_in = lines.chip->request_rising_edges(gpio.sync_in_line, "vimu sync-in");
  return lines;
}

std::optional<std::ofstream> open_sync_log(const std::string& path) {
  std::optional<std::ofstream> log;
  if (path.empty()) return log;
  log.emplace(path);
  if (!*log) throw std::runtime_error("cannot create " + path);
  *log << "edge_monotonic_ns,sample,late\n";
  return log;
}

void apply_realtime_settings(const RunSettings& settings) {
  std::vector<std::string> notes;
  if (settings.realtime) drivers::realtime::minimize_timer_slack();
  if (settings.realtime && settings.priority > 0) notes.push_back(drivers::realtime::request_fifo_priority(settings.priority));
  if (settings.realtime && settings.lock_memory) notes.push_back(drivers::realtime::lock_memory());
  for (const auto& note : notes) fmt::print(stderr, "vimu emulate: {}\n", note);
}

// A pty prints the path a receiver opens and, with --wait-reader, waits for one.
void wait_for_reader(const OpenLink& open, const RunSettings& settings) {
  if (open.serial == nullptr || open.serial->slave_path().empty()) return;
  fmt::print("{}\n", open.serial->describe());  // "pty PATH[ -> /dev/pts/N]"
  std::fflush(stdout);
  if (settings.wait_reader_s <= 0) return;
  const std::int64_t give_up = drivers::monotonic_ns() + static_cast<std::int64_t>(settings.wait_reader_s * 1e9);
  while (!open.serial->peer_connected() && !g_stop.load()) {
    if (drivers::monotonic_ns() > give_up) {
      throw std::runtime_error(
          fmt::format("no reader opened {} within {} s (--wait-reader)", open.serial->reader_path(), settings.wait_reader_s));
    }
    usleep(5000);
  }
}

// The sample loop: one tick is a core step, its faults, its frames on the link and its pulses.
struct SampleLoop {
  const RunSettings& settings;
  OpenLink& open;
  firmware::ImuEmulator& imu;
  FaultInjector& injector;
  drivers::realtime::TickClock& clock;
  drivers::gpio::SyncSignals& signals;
  std::optional<std::ofstream>& sync_log;
  TruthFeed* feed;
  SampleObserver* observer;
  std::int64_t realtime_offset_ns = 0;
  std::int64_t period_ns = 0;
  drivers::realtime::LatenessHistogram lateness{};
  std::uint64_t caught_up = 0, sent_samples = 0, feed_end = 0, ticks = 0;
  firmware::StepOutput out{};
  TickFrames tick{};

  void send_tick(std::uint64_t k) {
    if (tick.delay_ns > 0) {
      const timespec pause{static_cast<time_t>(tick.delay_ns / 1000000000), static_cast<long>(tick.delay_ns % 1000000000)};
      clock_nanosleep(CLOCK_MONOTONIC, 0, &pause, nullptr);
    }
    // Real time: the budget is the next tick's due time; fast: wait for the link up to 5 s.
    const std::int64_t deadline =
        settings.realtime ? std::max(clock.due_ns(k + 1), drivers::monotonic_ns() + 200000) : drivers::monotonic_ns() + 5000000000LL;
    const std::int64_t stamp = settings.realtime ? drivers::realtime_ns() : realtime_offset_ns + clock.due_ns(k);
    for (std::size_t i = 0; i < tick.count; ++i) open.link->send(tick.frames[i], stamp, deadline);
  }

  // false: the feed ended before sample k.
  bool step(std::uint64_t k) {
    if (settings.realtime) {
      const std::int64_t late = clock.wait_for(k);
      lateness.add(late);
      if (late >= period_ns) ++caught_up;
    }
    firmware::TruthSample fed{};
    if (feed != nullptr && !feed->next(fed)) {
      feed_end = k;
      return false;
    }
    drivers::gpio::SyncMark mark;
    if (signals.take_sync_flag(k, mark)) {
      imu.mark_sync_in();
      if (sync_log) *sync_log << mark.edge_ns << ',' << k << ',' << (mark.late ? 1 : 0) << '\n';
    }
    imu.step(out, feed != nullptr ? &fed : nullptr);
    injector.apply(k, out, tick);
    send_tick(k);
    signals.pulse(k);
    ++sent_samples;
    if (observer != nullptr) observer->on_sample(out);
    return true;
  }

  void run(std::uint64_t total, bool tty) {
    std::int64_t next_status_ns = drivers::monotonic_ns() + 1000000000;
    for (ticks = 0; ticks < total && !g_stop.load(); ++ticks) {
      if (!step(ticks)) break;
      if (tty && drivers::monotonic_ns() >= next_status_ns) {
        next_status_ns += 1000000000;
        fmt::print(stderr, "\r{} samples, {} frames, {} dropped, lateness p99 {:.0f} us   ", sent_samples,
                   open.link->counters().frames_sent, open.link->counters().frames_dropped,
                   static_cast<double>(lateness.quantile_ns(0.99)) / 1e3);
      }
    }
    injector.drain(tick);
    send_tick(ticks);
  }
};

// Prints what was injected and returns it for the report.
nlohmann::ordered_json report_injected(const FaultCounts& done) {
  nlohmann::ordered_json injected = nlohmann::ordered_json::object();
  for (std::size_t kind = 0; kind < kFaultKinds; ++kind) {
    const char* name = fault_kind_name(static_cast<FaultKind>(kind));
    injected[name] = {{"events", done.events[kind]}, {"samples", done.samples[kind]}, {"unobservable", done.unobservable[kind]}};
    if (done.events[kind] == 0) continue;
    fmt::print(
        stderr, "vimu emulate: injected {} {} ({} samples){}\n", done.events[kind], name, done.samples[kind],
        done.unobservable[kind] == 0
            ? std::string()
            : fmt::format(", {} of them unobservable by a receiver ({})", done.unobservable[kind],
                          kind == static_cast<std::size_t>(FaultKind::Delay) ? "not paced in real time" : "at the first or last sample"));
  }
  return injected;
}

void print_link_summary(const SampleLoop& loop, const firmware::ImuConfig& config, double wall_s, bool flushed) {
  const drivers::LinkCounters& c = loop.open.link->counters();
  fmt::print(stderr, "vimu emulate: {} samples at {} Hz on {} in {:.2f} s ({}): {} frames sent, {} dropped{}\n", loop.sent_samples,
             config.rate_hz, loop.open.link->describe(), wall_s, loop.settings.realtime ? "real time" : "fast", c.frames_sent,
             c.frames_dropped, flushed ? "" : ", output not drained at exit");
  if (c.busy_retries + c.interface_down + c.reopened > 0) {
    fmt::print(stderr, "vimu emulate: link busy {} times, down {} sends, reopened {} times\n", c.busy_retries, c.interface_down,
               c.reopened);
  }
  const auto& lateness = loop.lateness;
  if (loop.settings.realtime && lateness.count() > 0) {
    fmt::print(stderr, "vimu emulate: tick lateness p50 {:.1f} us, p99 {:.1f} us, p99.9 {:.1f} us, max {:.1f} us; {} ticks caught up\n",
               static_cast<double>(lateness.quantile_ns(0.5)) / 1e3, static_cast<double>(lateness.quantile_ns(0.99)) / 1e3,
               static_cast<double>(lateness.quantile_ns(0.999)) / 1e3, static_cast<double>(lateness.max_ns()) / 1e3, loop.caught_up);
  }
}

void print_gpio_summary(const SyncLines& lines, const drivers::gpio::SyncSignals& signals, const GpioSettings& gpio) {
  if (!lines.any) return;
  const auto& g = signals.counters();
  fmt::print(stderr,
             "vimu emulate: GPIO ({} via libgpiod {}): {} data-ready pulses, {} camera triggers, {} sync-in edges "
             "({} flagged in the nearest sample, {} in the next)\n",
             gpio.chip, drivers::gpio::libgpiod_api(), g.data_ready_pulses, g.camera_triggers, g.sync_edges, g.sync_flagged_nearest,
             g.sync_flagged_late);
}

void close_sync_log(std::optional<std::ofstream>& sync_log, const std::string& path) {
  if (!sync_log) return;
  sync_log->close();
  if (!*sync_log) {
    drivers::cut_to_last_record(path);  // whole rows only, as every log
    throw std::runtime_error("cannot write " + path);
  }
}

void write_report(const SampleLoop& loop, const firmware::ImuConfig& config, double wall_s, bool flushed,
                  const nlohmann::ordered_json& injected) {
  const drivers::LinkCounters& c = loop.open.link->counters();
  const nlohmann::ordered_json json = {{"samples", loop.sent_samples},
                                       {"rate_hz", config.rate_hz},
                                       {"start_realtime_ns", loop.realtime_offset_ns + loop.clock.due_ns(0)},
                                       {"link", loop.open.link->describe()},
                                       {"mode", loop.settings.realtime ? "realtime" : "fast"},
                                       {"wall_s", wall_s},
                                       {"frames_sent", c.frames_sent},
                                       {"frames_dropped", c.frames_dropped},
                                       {"busy_retries", c.busy_retries},
                                       {"interface_down", c.interface_down},
                                       {"reopened", c.reopened},
                                       {"drained", flushed},
                                       {"lateness", lateness_json(loop.lateness)},
                                       {"caught_up", loop.caught_up},
                                       {"feed_underruns", loop.imu.feed_underruns()},
                                       {"injected", injected}};
  drivers::write_text_file(loop.settings.report_json, json.dump(2) + "\n");
}

}  // namespace

int run(firmware::ImuConfig config, const RunSettings& settings, TruthFeed* feed, SampleObserver* observer) {
  if (config.rate_hz == 0 || config.rate_hz > kMaxRateHz) {
    throw std::runtime_error(fmt::format("rate {} Hz is outside the emulator's 1 Hz to 10 kHz", config.rate_hz));
  }
  check_capacity(settings.link, settings, config.rate_hz);
  OpenLink open = open_link(settings.link, settings);
  config.encoding = open.encoding;
  firmware::ImuEmulator imu;
  if (const auto error = imu.configure(config); error != firmware::ConfigError::None) {
    throw std::runtime_error(std::string("bad configuration: ") + imu.error_detail());
  }
  const SyncLines lines = open_sync_lines(settings.gpio, config.rate_hz);
  std::optional<std::ofstream> sync_log = open_sync_log(settings.gpio.sync_log);
  apply_realtime_settings(settings);
  wait_for_reader(open, settings);

  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  FaultInjector injector(settings.faults, config.seed, open.encoding, config.bus_base, config.node, settings.realtime);
  const std::int64_t period_ns = 1000000000 / config.rate_hz;
  drivers::realtime::TickClock clock(config.rate_hz, drivers::monotonic_ns() + 2 * period_ns,
                                     static_cast<std::int64_t>(settings.spin_us * 1000));
  const std::int64_t realtime_offset_ns = drivers::realtime_ns() - drivers::monotonic_ns();
  const std::int64_t started_ns = drivers::monotonic_ns();
  drivers::gpio::SyncSignals signals(lines.data_ready.get(), lines.data_ready_spec, lines.camera.get(), lines.camera_spec,
                                     lines.sync_in.get(), config.rate_hz, clock.due_ns(0));
  SampleLoop loop{settings, open, imu, injector, clock, signals, sync_log, feed, observer, realtime_offset_ns, period_ns};
  const bool tty = isatty(STDERR_FILENO) != 0;
  loop.run(settings.samples, tty);
  const bool flushed = open.link->flush(drivers::monotonic_ns() + 5000000000LL);
  if (open.log != nullptr) open.log->close();
  if (observer != nullptr) observer->close();
  const double wall_s = static_cast<double>(drivers::monotonic_ns() - started_ns) / 1e9;
  if (tty) fmt::print(stderr, "\n");

  print_link_summary(loop, config, wall_s, flushed);
  const nlohmann::ordered_json injected = report_injected(injector.counts());
  print_gpio_summary(lines, signals, settings.gpio);
  close_sync_log(sync_log, settings.gpio.sync_log);
  if (feed != nullptr && loop.feed_end > 0) fmt::print(stderr, "vimu emulate: motion feed ended after {} samples\n", loop.feed_end);
  if (!settings.report_json.empty()) write_report(loop, config, wall_s, flushed, injected);
  return open.link->counters().frames_dropped > 0 && settings.fail_on_drop ? 1 : 0;
}

}  // namespace vimu::boards::linux_board
