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

}  // namespace

int run(firmware::ImuConfig config, const RunSettings& settings, TruthFeed* feed, SampleObserver* observer) {
  const LinkSpec& spec = settings.link;
  if (config.rate_hz == 0 || config.rate_hz > kMaxRateHz) {
    throw std::runtime_error(fmt::format("rate {} Hz is outside the emulator's 1 Hz to 10 kHz", config.rate_hz));
  }
  check_capacity(spec, settings, config.rate_hz);
  OpenLink open = open_link(spec, settings);
  config.encoding = open.encoding;
  firmware::ImuEmulator imu;
  if (const auto error = imu.configure(config); error != firmware::ConfigError::None) {
    throw std::runtime_error(std::string("bad configuration: ") + imu.error_detail());
  }
  const std::vector<FaultSpec>& faults = settings.faults;

  // GPIO sync lines (libgpiod); opened before the loop so that a missing chip stops here.
  std::unique_ptr<drivers::gpio::GpiodChip> chip;
  std::unique_ptr<drivers::gpio::OutputLine> data_ready_line, camera_line;
  std::unique_ptr<drivers::gpio::InputLine> sync_in_line;
  const GpioSettings& gpio = settings.gpio;
  const drivers::gpio::PulseSpec data_ready_spec{gpio.data_ready_width_ns, 1}, camera_spec{gpio.camera_width_ns, gpio.camera_divider};
  const bool any_gpio = gpio.data_ready || gpio.camera_trigger || gpio.sync_in;
  if (any_gpio) {
    const std::int64_t period = 1000000000 / config.rate_hz;
    if (data_ready_spec.width_ns >= period || camera_spec.width_ns >= period) {
      throw std::runtime_error("a GPIO pulse width must be shorter than the sample period");
    }
    chip = std::make_unique<drivers::gpio::GpiodChip>(gpio.chip);
    if (gpio.data_ready) data_ready_line = chip->request_output(gpio.data_ready_line, "vimu data-ready");
    if (gpio.camera_trigger) camera_line = chip->request_output(gpio.camera_line, "vimu camera-trigger");
    if (gpio.sync_in) sync_in_line = chip->request_rising_edges(gpio.sync_in_line, "vimu sync-in");
  }
  std::optional<std::ofstream> sync_log;
  if (!gpio.sync_log.empty()) {
    sync_log.emplace(gpio.sync_log);
    if (!*sync_log) throw std::runtime_error("cannot create " + gpio.sync_log);
    *sync_log << "edge_monotonic_ns,sample,late\n";
  }

  std::vector<std::string> notes;
  if (settings.realtime) drivers::realtime::minimize_timer_slack();
  if (settings.realtime && settings.priority > 0) notes.push_back(drivers::realtime::request_fifo_priority(settings.priority));
  if (settings.realtime && settings.lock_memory) notes.push_back(drivers::realtime::lock_memory());
  for (const auto& note : notes) fmt::print(stderr, "vimu emulate: {}\n", note);

  if (open.serial != nullptr && !open.serial->slave_path().empty()) {
    fmt::print("{}\n", open.serial->describe());  // "pty PATH[ -> /dev/pts/N]": PATH is what a receiver opens
    std::fflush(stdout);
    if (settings.wait_reader_s > 0) {
      const std::int64_t give_up = drivers::monotonic_ns() + static_cast<std::int64_t>(settings.wait_reader_s * 1e9);
      while (!open.serial->peer_connected() && !g_stop.load()) {
        if (drivers::monotonic_ns() > give_up) {
          throw std::runtime_error(
              fmt::format("no reader opened {} within {} s (--wait-reader)", open.serial->reader_path(), settings.wait_reader_s));
        }
        usleep(5000);
      }
    }
  }

  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  FaultInjector injector(faults, config.seed, open.encoding, config.bus_base, config.node, settings.realtime);
  const std::uint64_t total = settings.samples;
  const std::int64_t period_ns = 1000000000 / config.rate_hz;
  drivers::realtime::TickClock clock(config.rate_hz, drivers::monotonic_ns() + 2 * period_ns,
                                     static_cast<std::int64_t>(settings.spin_us * 1000));
  const std::int64_t realtime_offset = drivers::realtime_ns() - drivers::monotonic_ns();
  drivers::realtime::LatenessHistogram lateness;
  std::uint64_t caught_up = 0, sent_samples = 0, feed_end = 0;
  const bool tty = isatty(STDERR_FILENO) != 0;
  std::int64_t next_status_ns = drivers::monotonic_ns() + 1000000000;
  firmware::StepOutput out;
  TickFrames tick;
  const std::int64_t started_ns = drivers::monotonic_ns();
  drivers::gpio::SyncSignals signals(data_ready_line.get(), data_ready_spec, camera_line.get(), camera_spec, sync_in_line.get(),
                                     config.rate_hz, clock.due_ns(0));

  auto send_tick = [&](const TickFrames& frames, std::uint64_t k) {
    if (frames.delay_ns > 0) {
      const timespec pause{static_cast<time_t>(frames.delay_ns / 1000000000), static_cast<long>(frames.delay_ns % 1000000000)};
      clock_nanosleep(CLOCK_MONOTONIC, 0, &pause, nullptr);
    }
    // Real time: the budget is the next tick's due time; fast: wait for the link up to 5 s.
    const std::int64_t deadline =
        settings.realtime ? std::max(clock.due_ns(k + 1), drivers::monotonic_ns() + 200000) : drivers::monotonic_ns() + 5000000000LL;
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
    if (feed != nullptr) {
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
    if (observer != nullptr) observer->on_sample(out);
    if (tty && drivers::monotonic_ns() >= next_status_ns) {
      next_status_ns += 1000000000;
      fmt::print(stderr, "\r{} samples, {} frames, {} dropped, lateness p99 {:.0f} us   ", sent_samples, open.link->counters().frames_sent,
                 open.link->counters().frames_dropped, static_cast<double>(lateness.quantile_ns(0.99)) / 1e3);
    }
  }
  injector.drain(tick);
  send_tick(tick, k);
  const bool flushed = open.link->flush(drivers::monotonic_ns() + 5000000000LL);
  if (open.log != nullptr) open.log->close();
  if (observer != nullptr) observer->close();
  const double wall_s = static_cast<double>(drivers::monotonic_ns() - started_ns) / 1e9;
  if (tty) fmt::print(stderr, "\n");

  const drivers::LinkCounters& c = open.link->counters();
  fmt::print(stderr, "vimu emulate: {} samples at {} Hz on {} in {:.2f} s ({}): {} frames sent, {} dropped{}\n", sent_samples,
             config.rate_hz, open.link->describe(), wall_s, settings.realtime ? "real time" : "fast", c.frames_sent, c.frames_dropped,
             flushed ? "" : ", output not drained at exit");
  if (c.busy_retries + c.interface_down + c.reopened > 0) {
    fmt::print(stderr, "vimu emulate: link busy {} times, down {} sends, reopened {} times\n", c.busy_retries, c.interface_down,
               c.reopened);
  }
  if (settings.realtime && lateness.count() > 0) {
    fmt::print(stderr, "vimu emulate: tick lateness p50 {:.1f} us, p99 {:.1f} us, p99.9 {:.1f} us, max {:.1f} us; {} ticks caught up\n",
               static_cast<double>(lateness.quantile_ns(0.5)) / 1e3, static_cast<double>(lateness.quantile_ns(0.99)) / 1e3,
               static_cast<double>(lateness.quantile_ns(0.999)) / 1e3, static_cast<double>(lateness.max_ns()) / 1e3, caught_up);
  }
  nlohmann::ordered_json injected = nlohmann::ordered_json::object();
  const FaultCounts& faults_done = injector.counts();
  for (std::size_t kind = 0; kind < kFaultKinds; ++kind) {
    injected[fault_kind_name(static_cast<FaultKind>(kind))] = {
        {"events", faults_done.events[kind]}, {"samples", faults_done.samples[kind]}, {"unobservable", faults_done.unobservable[kind]}};
    if (faults_done.events[kind] == 0) continue;
    fmt::print(
        stderr, "vimu emulate: injected {} {} ({} samples){}\n", faults_done.events[kind], fault_kind_name(static_cast<FaultKind>(kind)),
        faults_done.samples[kind],
        faults_done.unobservable[kind] == 0
            ? std::string()
            : fmt::format(", {} of them unobservable by a receiver ({})", faults_done.unobservable[kind],
                          kind == static_cast<std::size_t>(FaultKind::Delay) ? "not paced in real time" : "at the first or last sample"));
  }
  if (any_gpio) {
    const auto& g = signals.counters();
    fmt::print(stderr,
               "vimu emulate: GPIO ({} via libgpiod {}): {} data-ready pulses, {} camera triggers, {} sync-in edges "
               "({} flagged in the nearest sample, {} in the next)\n",
               settings.gpio.chip, drivers::gpio::libgpiod_api(), g.data_ready_pulses, g.camera_triggers, g.sync_edges,
               g.sync_flagged_nearest, g.sync_flagged_late);
  }
  if (sync_log) {
    sync_log->close();
    if (!*sync_log) {
      drivers::cut_to_last_record(gpio.sync_log);  // whole rows only, as every log
      throw std::runtime_error("cannot write " + gpio.sync_log);
    }
  }
  if (feed != nullptr && feed_end > 0) fmt::print(stderr, "vimu emulate: motion feed ended after {} samples\n", feed_end);
  if (!settings.report_json.empty()) {
    const nlohmann::ordered_json json = {{"samples", sent_samples},
                                         {"rate_hz", config.rate_hz},
                                         {"start_realtime_ns", realtime_offset + clock.due_ns(0)},
                                         {"link", open.link->describe()},
                                         {"mode", settings.realtime ? "realtime" : "fast"},
                                         {"wall_s", wall_s},
                                         {"frames_sent", c.frames_sent},
                                         {"frames_dropped", c.frames_dropped},
                                         {"busy_retries", c.busy_retries},
                                         {"interface_down", c.interface_down},
                                         {"reopened", c.reopened},
                                         {"drained", flushed},
                                         {"lateness", lateness_json(lateness)},
                                         {"caught_up", caught_up},
                                         {"feed_underruns", imu.feed_underruns()},
                                         {"injected", injected}};
    drivers::write_text_file(settings.report_json, json.dump(2) + "\n");
  }
  return c.frames_dropped > 0 && settings.fail_on_drop ? 1 : 0;
}

}  // namespace vimu::boards::linux_board
