// vimu emulate: the command line and the file formats (the truth CSV, a motion feed); the run
// itself (tick clock, link, fault injection, GPIO) is the Linux board (boards/linux).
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
#include "vimu/host/io/input_file.hpp"
#include "vimu/host/io/path_guard.hpp"
#include "profile/profile_choice.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"
#include "emulate_settings.hpp"
#include "vimu/boards/linux/linux_board.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/protocol/ids.hpp"

namespace vimu::tools {
namespace {

// Noise-free ground truth as an EuRoC state CSV (state_groundtruth_estimate0/data.csv).
class TruthWriter final : public boards::linux_board::SampleObserver {
 public:
  // `gravity_m_s2`: the emulated world's, written as a comment (0: unknown, as with a feed).
  TruthWriter(const std::string& path, double gravity_m_s2) : file_(path) {
    file_.write(kEurocStateHeader);
    if (gravity_m_s2 > 0) file_.write(fmt::format("{}{:.9g}\n", host::trajectory::kGravityComment, gravity_m_s2));
  }
  void on_sample(const firmware::StepOutput& out) override {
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
  void close() override { file_.close(); }

 private:
  CheckedFile file_;
};

// A truth feed from an EuRoC imu0-format CSV (timestamp ns, body rate rad/s, specific force
// m/s^2): the emulator adds its errors to these ideal values, one line per tick.
class FeedReader final : public boards::linux_board::TruthFeed {
 public:
  FeedReader(const std::string& path, std::uint32_t rate_hz)
      : file_(path, "motion feed"), reader_(file_.stream(), path), period_ns_(1e9 / rate_hz) {}
  // False at the end of the file.
  bool next(firmware::TruthSample& out) override {
    host::trajectory::ImuRow row;
    if (!reader_.next(row)) {
      if (!have_last_) throw std::runtime_error(file_.path() + ": no samples in the motion feed (an EuRoC imu0 CSV with rows is needed)");
      return false;
    }
    if (have_last_) {
      const double step = static_cast<double>(row.time_ns - last_ns_);
      if (std::fabs(step - period_ns_) > 0.01 * period_ns_) {
        throw std::runtime_error(fmt::format("{}:{}: timestamp step {:.0f} ns does not match --rate ({:.0f} ns)", file_.path(),
                                             reader_.line_number(), step, period_ns_));
      }
    }
    have_last_ = true;
    last_ns_ = row.time_ns;
    out = firmware::TruthSample{};
    out.time_ns = row.time_ns;
    for (int i = 0; i < 3; ++i) {
      out.gyro_rad_s[static_cast<std::size_t>(i)] = to_q32(row.gyro_rad_s[i]);
      out.specific_force_m_s2[static_cast<std::size_t>(i)] = to_q32(row.accel_m_s2[i]);
    }
    return true;
  }
  std::string torn_note() const { return reader_.torn_note(); }

 private:
  host::io::InputFile file_;
  host::trajectory::EurocImuReader reader_;
  double period_ns_;
  bool have_last_ = false;
  std::int64_t last_ns_ = 0;
};

}  // namespace

boards::linux_board::GpioSettings gpio_settings(const EmulateSettings& settings) {
  boards::linux_board::GpioSettings gpio;
  gpio.chip = settings.gpio_chip;
  gpio.sync_log = settings.sync_log;
  const bool any_gpio = !settings.data_ready.empty() || !settings.camera_trigger.empty() || !settings.sync_in.empty();
  if (!any_gpio) return gpio;
  if (settings.gpio_chip.empty()) throw std::runtime_error("--data-ready, --camera-trigger and --sync-in need --gpio-chip");
  if (!settings.data_ready.empty()) {
    const std::vector<double> ready = parse_line_spec("--data-ready", settings.data_ready, 2);
    gpio.data_ready = true;
    gpio.data_ready_line = static_cast<unsigned>(ready[0]);
    if (ready.size() > 1) gpio.data_ready_width_ns = static_cast<std::int64_t>(ready[1] * 1000);
  }
  if (!settings.camera_trigger.empty()) {
    const std::vector<double> camera = parse_line_spec("--camera-trigger", settings.camera_trigger, 3);
    if (camera.size() < 2 || camera[1] < 1) throw std::runtime_error("--camera-trigger needs OFFSET:DIVIDER (divider >= 1)");
    gpio.camera_trigger = true;
    gpio.camera_line = static_cast<unsigned>(camera[0]);
    gpio.camera_divider = static_cast<std::uint32_t>(camera[1]);
    if (camera.size() > 2) gpio.camera_width_ns = static_cast<std::int64_t>(camera[2] * 1000);
  }
  if (!settings.sync_in.empty()) {
    gpio.sync_in = true;
    gpio.sync_in_line = static_cast<unsigned>(parse_line_spec("--sync-in", settings.sync_in, 1)[0]);
  }
  return gpio;
}

boards::linux_board::RunSettings run_settings(const EmulateSettings& settings, const drivers::LinkSpec& spec) {
  boards::linux_board::RunSettings run;
  run.link = spec;
  run.samples = settings.count > 0 ? settings.count : static_cast<std::uint64_t>(std::llround(settings.duration_s * settings.rate_hz));
  run.realtime = settings.realtime;
  for (const std::string& text : settings.inject) run.faults.push_back(boards::linux_board::parse_fault(text));
  run.gpio = gpio_settings(settings);
  run.spin_us = settings.spin_us;
  run.priority = settings.priority;
  run.lock_memory = settings.lock_memory;
  run.wait_reader_s = settings.wait_reader_s;
  run.log_interface = settings.log_interface;
  run.bitrate = settings.bitrate;
  run.data_bitrate = settings.data_bitrate;
  run.report_json = settings.report_json;
  run.fail_on_drop = settings.fail_on_drop;
  return run;
}

int run_emulate(EmulateSettings settings) {
  const drivers::LinkSpec spec = drivers::parse_link(settings.link);
  const bool log_link = spec.kind == drivers::LinkKind::Candump || spec.kind == drivers::LinkKind::CandumpFd;
  host::io::refuse_outputs_over_inputs({{"the motion feed", settings.motion.rfind("feed:", 0) == 0 ? settings.motion.substr(5) : ""},
                                        {"--profile-file", settings.profile_file}},
                                       {{"--truth", settings.truth},
                                        {"--report-json", settings.report_json},
                                        {"--sync-log", settings.sync_log},
                                        {"the candump log", log_link ? spec.target : ""}});
  const ChosenProfile chosen = choose_profile(settings.profile, settings.profile_file);
  if (settings.rate_hz == 0) settings.rate_hz = chosen.config.rate_hz;
  if (settings.rate_hz > boards::linux_board::kMaxRateHz) {
    throw std::runtime_error(fmt::format("rate {} Hz is above the emulator's 10 kHz limit", settings.rate_hz));
  }
  const boards::linux_board::RunSettings run = run_settings(settings, spec);
  firmware::ImuConfig config = chosen.config;
  config.rate_hz = static_cast<std::uint16_t>(settings.rate_hz);
  config.node = settings.node;
  config.seed = settings.seed;
  config.enabled_terms = settings.enabled_terms;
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
  std::optional<TruthWriter> truth;
  if (!settings.truth.empty()) {
    const double gravity = config.motion == firmware::MotionKind::Course   ? from_q32(firmware::kCourseGravity_m_s2)
                           : config.motion == firmware::MotionKind::Static ? from_q32(config.gravity_m_s2)
                                                                           : 0.0;
    truth.emplace(settings.truth, gravity);
  }
  config.truth_pose = truth.has_value();  // the course's pose only feeds the truth file (frames are the same)
  const int status = boards::linux_board::run(config, run, feed ? &*feed : nullptr, truth ? &*truth : nullptr);
  if (feed && !feed->torn_note().empty()) fmt::print(stderr, "vimu emulate: {}\n", feed->torn_note());
  return status == 0 ? kExitOk : kExitFailure;
}

Command add_emulate_command(cli::App& app) {
  auto cli = std::make_shared<EmulateSettings>();
  auto config_path = std::make_shared<std::string>();
  cli::App* command = app.add_subcommand(
      "emulate", "Run the emulated IMU on a link in real time (or --fast): SocketCAN, serial, a pty, or a candump -L log");
  command
      ->add_option("--config", *config_path, "YAML file with the same settings (keys as the long options, '-' as '_'); flags override it")
      ->check(cli::ExistingFile);
  auto table = std::make_shared<OptionTable<EmulateSettings>>(emulate_option_table());
  table->add_to(*command, *cli);
  for (const char* name : {"link", "profile", "seed", "clock-drift-ppm", "motion", "duration", "priority", "bitrate", "data-bitrate",
                           "log-interface", "wait-reader", "spin-us"}) {
    table->option(name)->capture_default_str();
  }
  table->option("profile-file")->excludes(table->option("profile"));
  return {command, [table, cli, config_path] {
            EmulateSettings settings;
            if (!config_path->empty()) settings = load_emulate_settings(*table, *config_path);
            table->apply_given(*cli, settings);
            if (table->option("profile")->count() > 0) settings.profile_file.clear();
            return run_emulate(settings);
          }};
}

}  // namespace vimu::tools
