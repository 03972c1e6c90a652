// The daemon library (host/daemon): alarms kept per node, the status renderings (Prometheus
// text grouped with HELP and TYPE, the live view showing every node), the node pipeline's
// gravity against a closed form, and the whole daemon with four nodes on one bus.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "vimu/host/daemon/alarms.hpp"
#include "vimu/host/daemon/host_daemon.hpp"
#include "vimu/host/daemon/status_text.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::host::daemon {
namespace {

constexpr NoiseMonitor::Quanta kQuanta = {1e-9, 1e-9, 1e-9, 1e-8, 1e-8, 1e-8};

NodeStatus node_with_gyro_n(std::uint8_t node, double n) {
  NodeStatus s;
  s.node = node;
  s.samples = 1000;
  s.noise_fitted = true;
  for (std::size_t c = 0; c < 3; ++c) {
    s.noise[c].white.identified = true;
    s.noise[c].white.estimate = n;
    s.noise[c].white.source = node == 1 ? "moving" : "still";
  }
  s.moving = node == 1;
  s.still_s = node == 1 ? 0 : 123.5;
  s.moving_s = node == 1 ? 40 : 0;
  return s;
}

TEST(Alarms, StateIsPerNode) {
  AlarmSet alarms({parse_alarm("gyro_n>0.01")});
  std::vector<AlarmEvent> events;
  for (int round = 0; round < 6; ++round) {
    HostStatus status;
    // Node 2 is noisy for four rounds, then calm; nodes 0, 1, 3 always calm. With one state
    // for all nodes the alarm would raise and clear every round.
    status.nodes = {node_with_gyro_n(0, 0.001), node_with_gyro_n(1, 0.002), node_with_gyro_n(2, round < 4 ? 0.05 : 0.003),
                    node_with_gyro_n(3, 0.001)};
    alarms.evaluate(status);
    events.insert(events.end(), status.events.begin(), status.events.end());
    for (const NodeStatus& n : status.nodes) {
      ASSERT_EQ(n.alarms.size(), 1U);
      EXPECT_EQ(n.alarms[0].active, n.node == 2 && round < 4) << "node " << int{n.node} << " round " << round;
    }
  }
  ASSERT_EQ(events.size(), 2U);
  EXPECT_TRUE(events[0].raised);
  EXPECT_FALSE(events[1].raised);
  EXPECT_EQ(events[0].node, 2);
  EXPECT_EQ(events[1].node, 2);
}

TEST(Alarms, UnknownQuantityAndBadNumbersAreRefused) {
  EXPECT_THROW(parse_alarm("gyro_q>1"), std::invalid_argument);
  EXPECT_THROW(parse_alarm("gyro_n>nan"), std::invalid_argument);
  EXPECT_THROW(parse_alarm("gyro_n>"), std::invalid_argument);
  EXPECT_THROW(parse_alarm("loss_rate"), std::invalid_argument);
  EXPECT_EQ(parse_alarm("drift_ppm<-3.5").threshold, -3.5);
}

TEST(Alarms, AnUnknownValueLeavesTheStateAlone) {
  AlarmSet alarms({parse_alarm("drift_ppm>50")});
  HostStatus status;
  NodeStatus n;
  n.clock_valid = true;
  n.drift_ppm = 80;
  status.nodes = {n};
  alarms.evaluate(status);
  EXPECT_TRUE(status.nodes[0].alarms[0].active);
  status.events.clear();
  status.nodes[0].clock_valid = false;  // not known now: neither cleared nor raised
  alarms.evaluate(status);
  EXPECT_TRUE(status.nodes[0].alarms[0].active);
  EXPECT_TRUE(status.events.empty());
}

HostStatus four_node_status() {
  HostStatus status;
  for (std::uint8_t node = 0; node < 4; ++node) {
    NodeStatus n = node_with_gyro_n(node, 0.001 * (node + 1));
    n.noise[3].white.identified = false;  // accel_x N not identified: must not be exported
    n.noise[3].white.estimate = 0.123;    // (a stale value no writer may show)
    n.clock_valid = node != 1;
    n.drift_ppm = 12.5;
    n.alarms = {{"gyro_n>0.003", node >= 2, node >= 2 ? 1U : 0U, 0.0}};
    status.nodes.push_back(n);
  }
  return status;
}

TEST(StatusText, PrometheusFamiliesAreGroupedWithHelpAndType) {
  const std::string text = prometheus_text(four_node_status());
  std::istringstream in(text);
  std::string line, current;
  std::set<std::string> finished, helped, typed;
  std::map<std::string, std::set<std::string>> nodes_of;
  while (std::getline(in, line)) {
    if (line.rfind("# HELP ", 0) == 0) {
      helped.insert(line.substr(7, line.find(' ', 7) - 7));
      continue;
    }
    if (line.rfind("# TYPE ", 0) == 0) {
      const std::string name = line.substr(7, line.find(' ', 7) - 7);
      EXPECT_TRUE(helped.count(name)) << name << " typed before its HELP";
      typed.insert(name);
      if (!current.empty()) finished.insert(current);
      EXPECT_FALSE(finished.count(name)) << name << " appears twice";
      current = name;
      continue;
    }
    const std::string name = line.substr(0, line.find_first_of("{ "));
    EXPECT_EQ(name, current) << "sample outside its family: " << line;
    EXPECT_TRUE(typed.count(name)) << line;
    if (name.size() > 6 && name.compare(name.size() - 6, 6, "_total") == 0) {
      EXPECT_NE(text.find("# TYPE " + name + " counter"), std::string::npos) << name;
    }
    const std::size_t at = line.find("node=\"");
    if (at != std::string::npos) nodes_of[name].insert(line.substr(at + 6, 1));
  }
  EXPECT_EQ(nodes_of["vimu_samples_total"], (std::set<std::string>{"0", "1", "2", "3"}));
  EXPECT_EQ(nodes_of["vimu_clock_drift_ratio"], (std::set<std::string>{"0", "2", "3"}));  // node 1 not valid: absent
  EXPECT_EQ(text.find("\nvimu_accel_white_noise_meters_per_second_sqrt_second{"), std::string::npos) << "an unidentified term was exported";
  EXPECT_NE(text.find("\nvimu_gyro_white_noise_radians_per_sqrt_second{node=\"3\",axis=\"gyro_z\",source=\"still\"} 0.004\n"),
            std::string::npos);
  EXPECT_NE(text.find("\nvimu_gyro_white_noise_radians_per_sqrt_second{node=\"1\",axis=\"gyro_x\",source=\"moving\"} 0.002\n"),
            std::string::npos);
  // Still or moving, still seconds, and per term identified or not with its source.
  EXPECT_NE(text.find("\nvimu_moving{node=\"1\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("\nvimu_moving{node=\"0\"} 0\n"), std::string::npos);
  EXPECT_NE(text.find("\nvimu_still_seconds_total{node=\"2\"} 123.5\n"), std::string::npos);
  EXPECT_NE(text.find("\nvimu_noise_identified{node=\"0\",axis=\"accel_x\",term=\"N\",source=\"none\"} 0\n"), std::string::npos);
  EXPECT_NE(text.find("\nvimu_noise_identified{node=\"2\",axis=\"gyro_y\",term=\"N\",source=\"still\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("vimu_alarm_active{node=\"2\",alarm=\"gyro_n>0.003\"} 1"), std::string::npos);
  EXPECT_NE(text.find("vimu_alarm_active{node=\"0\",alarm=\"gyro_n>0.003\"} 0"), std::string::npos);
}

TEST(StatusText, LiveViewShowsEveryNode) {
  const std::vector<std::string> lines = live_view_lines(four_node_status());
  std::vector<std::string> heads;
  for (const std::string& line : lines) {
    if (line.rfind("node ", 0) == 0) heads.push_back(line.substr(0, 6));
  }
  EXPECT_EQ(heads, (std::vector<std::string>{"node 0", "node 1", "node 2", "node 3"}));
  EXPECT_EQ(lines.size(), 4U * (3 + 6));
  // The still/moving line, and the source of each N.
  EXPECT_NE(std::find(lines.begin(), lines.end(), "  MOVING: still 0 s, moving 40 s, gaps 0"), lines.end());
  EXPECT_NE(std::find(lines.begin(), lines.end(), "  still: still 123.5 s, moving 0 s, gaps 0"), lines.end());
  std::size_t moving_sources = 0;
  for (const std::string& line : lines) moving_sources += line.find("(moving)") != std::string::npos ? 1U : 0U;
  EXPECT_EQ(moving_sources, 3U);  // node 1's three gyro axes
  // accel_x's N is not identified: said so on every node, its stale estimate never shown.
  std::size_t accel_x_lines = 0;
  for (const std::string& line : lines) {
    if (line.find("accel_x") == std::string::npos) continue;
    ++accel_x_lines;
    EXPECT_NE(line.find("not identified"), std::string::npos) << line;
    EXPECT_EQ(line.find("0.123"), std::string::npos) << line;
  }
  EXPECT_EQ(accel_x_lines, 4U);
}

// A sensor at rest, level, in a world whose gravity is 9.81: integrated with that gravity
// it stays put; with the standard 9.80665 it falls 0.5 * 0.00335 * t^2 (the issue-12 error).
TEST(NodePipeline, IntegratesWithTheNodesGravity) {
  for (double host_gravity : {9.81, 9.80665}) {
    PipelineSettings settings;
    settings.initial_state = integration::NavState{};
    NodePipeline pipeline(0, settings, Gravity{host_gravity, "test", false}, kQuanta);
    for (std::int64_t k = 0; k <= 2000; ++k) {  // 10 s at 200 Hz
      ImuSample s;
      s.sensor_time_ns = k * 5'000'000;
      s.host_time_ns = s.sensor_time_ns;
      s.receive_time_ns = s.host_time_ns;
      s.accel_m_s2 = {0, 0, 9.81};
      pipeline.add(s);
    }
    ASSERT_NE(pipeline.state(), nullptr);
    const double expected_z = 0.5 * (9.81 - host_gravity) * 100.0;
    EXPECT_NEAR(pipeline.state()->position_m.z(), expected_z, 1e-6) << host_gravity;
  }
}

TEST(NodePipeline, MeasuresGravityAtAlignmentWhenAsked) {
  PipelineSettings settings;
  NodePipeline pipeline(0, settings, Gravity{9.80665, "standard", true}, kQuanta);
  for (std::int64_t k = 0; k <= 400; ++k) {
    ImuSample s;
    s.sensor_time_ns = s.host_time_ns = s.receive_time_ns = k * 5'000'000;
    s.accel_m_s2 = {0.3, -0.2, 9.79};
    pipeline.add(s);
  }
  EXPECT_NEAR(pipeline.gravity().m_s2, std::sqrt(0.09 + 0.04 + 9.79 * 9.79), 1e-9);
  EXPECT_EQ(pipeline.gravity().source, "measured at alignment");
}

class RecordingSink final : public StatusSink {
 public:
  void publish(const HostStatus& status) override { statuses.push_back(status); }
  std::vector<HostStatus> statuses;
};

// Four nodes on one bus (two classic, two FD), node 2 ten times noisier: every node complete,
// a log and a status each, and node 2's alarm is its own.
TEST(HostDaemon, FourNodesOnOneBus) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vimu-daemon-test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  DaemonSettings settings;
  protocol::DeviceInfo info;
  info.output_rate_hz = 200;
  info.gyro_full_scale_dps = 2000;
  info.accel_full_scale_g = 8;
  settings.receiver.bus.fallback_info = info;
  settings.pipeline.log_dir = dir.string();
  settings.min_fit_samples = 1000;
  settings.alarms = {parse_alarm("gyro_n>0.03")};  // N is 0.01 on nodes 0, 1, 3 and 0.1 on node 2
  HostDaemon daemon(settings);
  RecordingSink sink;
  daemon.add_sink(&sink);
  std::mt19937_64 random(5);
  std::normal_distribution<double> unit;
  const std::int64_t start = 1'700'000'000'000'000'000LL;
  constexpr std::uint32_t kSamples = 4000;
  for (std::uint32_t k = 0; k < kSamples; ++k) {
    for (std::uint8_t node = 0; node < 4; ++node) {
      protocol::SampleRecord s;
      s.counter = k;
      s.sensor_time_ns = 5'000'000ULL * k + node * 777U;
      const double sigma_q31 = (node == 2 ? 0.1 : 0.01) * std::sqrt(200.0) / (2000 * M_PI / 180) * 2147483648.0;
      for (std::size_t a = 0; a < 3; ++a) {
        s.gyro_fs_q31[a] = static_cast<std::int32_t>(std::llround(sigma_q31 * unit(random)));
        s.accel_fs_q31[a] = static_cast<std::int32_t>(std::llround(1e6 * unit(random))) + (a == 2 ? 268435456 : 0);
      }
      s.temperature_degc_q8 = 25 * 256;
      const std::int64_t receive = start + 5'000'000LL * k + 100'000 + node * 1000;
      if (node % 2 == 0) {
        protocol::classic::SampleFrames frames;
        protocol::classic::encode_sample(s, protocol::kDefaultBusBaseId, node, frames);
        for (const auto& f : frames) daemon.push(f, receive);
      } else {
        protocol::CanFrame f;
        protocol::fd::encode_sample(s, protocol::kDefaultBusBaseId, node, f);
        daemon.push(f, receive);
      }
    }
    // A status every simulated second and a fit every ten: the caller gives the times.
    const std::int64_t now = 5'000'000LL * k;
    daemon.tick(now, start + now, {});
  }
  daemon.finish(5'000'000LL * kSamples, start + 5'000'000LL * kSamples, {});
  ASSERT_FALSE(sink.statuses.empty());
  const HostStatus& last = sink.statuses.back();
  EXPECT_TRUE(last.final);
  ASSERT_EQ(last.nodes.size(), 4U);
  for (const NodeStatus& n : last.nodes) {
    EXPECT_EQ(n.samples, kSamples) << int{n.node};
    EXPECT_EQ(n.lost + n.incomplete + n.implausible, 0U) << int{n.node};
    EXPECT_TRUE(n.noise_fitted) << int{n.node};
    ASSERT_EQ(n.alarms.size(), 1U);
    EXPECT_EQ(n.alarms[0].active, n.node == 2) << int{n.node};
    EXPECT_EQ(n.alarms[0].raised, n.node == 2 ? 1U : 0U) << int{n.node};
    std::ifstream csv(dir / ("imu" + std::to_string(n.node) + ".csv"));
    std::string row;
    std::size_t rows = 0;
    while (std::getline(csv, row)) rows += row.empty() || row[0] == '#' ? 0U : 1U;
    EXPECT_EQ(rows, kSamples) << int{n.node};
  }
  std::size_t events = 0;
  for (const HostStatus& s : sink.statuses) {
    for (const AlarmEvent& e : s.events) {
      EXPECT_EQ(e.node, 2);
      ++events;
    }
  }
  EXPECT_EQ(events, 1U);
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory3.tum"));
  std::filesystem::remove_all(dir);
}

TEST(FitScheduler, OneFitAtATime) {
  FitScheduler scheduler;
  NoiseMonitor monitor(kQuanta);
  for (int k = 0; k < 2000; ++k) monitor.add({0.001 * (k % 7), 0, 0, 0, 0, 9.8}, 5000000LL * k, 0);
  std::vector<NoiseSnapshot> snapshots = {monitor.snapshot(3, 0.005)};
  EXPECT_TRUE(scheduler.start(snapshots));
  EXPECT_FALSE(scheduler.start(snapshots));  // busy
  const auto results = scheduler.take(true);
  ASSERT_TRUE(results.has_value());
  ASSERT_EQ(results->size(), 1U);
  EXPECT_EQ((*results)[0].node, 3);
  EXPECT_FALSE(scheduler.busy());
}

}  // namespace
}  // namespace vimu::host::daemon
