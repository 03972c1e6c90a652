#include "vimu/host/status/status_sinks.hpp"

#include <cmath>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "vimu/host/daemon/status_text.hpp"

namespace vimu::host::status {
namespace {

using daemon::NodeStatus;
using nlohmann::json;

json term_json(const daemon::TermStatus& t) {
  // Unidentified terms have no estimate (null), never a number standing in for one.
  auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"estimate", t.identified ? number(t.estimate) : json(nullptr)},
          {"low", t.identified ? number(t.low) : json(nullptr)},
          {"high", number(t.high)},
          {"identified", t.identified},
          {"source", t.source}};
}

json noise_json(const NodeStatus& n) {
  json noise = json::object();
  if (!n.noise_fitted) return noise;
  for (std::size_t c = 0; c < daemon::kChannels; ++c) {
    noise[daemon::kChannelNames[c]] = {
        {"N", term_json(n.noise[c].white)}, {"K", term_json(n.noise[c].random_walk)}, {"B", term_json(n.noise[c].bias_instability)}};
  }
  return noise;
}

json counts_json(const NodeStatus& n) {
  return {{"samples", n.samples},
          {"lost", n.lost},
          {"incomplete", n.incomplete},
          {"startup_partial", n.startup_partial},
          {"corrupted", n.corrupted},
          {"misrouted", n.misrouted},
          {"bad_length", n.bad_length},
          {"bad_layout", n.bad_layout},
          {"duplicate", n.duplicate},
          {"stale", n.stale},
          {"reordered", n.reordered},
          {"implausible", n.implausible},
          {"unverified", n.unverified},
          {"restarts", n.restarts},
          {"resyncs", n.resyncs},
          {"info_changes", n.info_changes},
          {"samples_without_scale", n.samples_without_scale}};
}

}  // namespace

std::string node_status_json(const daemon::HostStatus& status, const NodeStatus& n) {
  json j = {{"time_ns", status.time_ns}, {"node", n.node}};
  j.update(counts_json(n));
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  j.update(json{{"rate_hz", daemon::sample_rate_hz(n)},
                {"arrival_rate_hz", daemon::arrival_rate_hz(n)},
                {"epoch", n.epoch},
                {"stream_state", n.stream_state},
                {"samples_held", n.samples_held},
                {"latency_above_minimum_p50_us", n.latency_above_minimum_p50_us},
                {"latency_above_minimum_p99_us", n.latency_above_minimum_p99_us},
                {"clock_valid", n.clock_valid},
                {"drift_ppm", n.clock_valid ? json(n.drift_ppm) : json(nullptr)},
                {"drift_estimate_ppm", n.drift_ppm},
                {"drift_half_width_ppm", finite(n.drift_half_width_ppm)},
                {"burst_samples", n.burst_samples},
                {"receive_steps", n.receive_steps},
                {"receive_step_total_ns", n.receive_step_total_ns},
                {"reconnects", status.link.reconnects},
                {"hangups", status.link.hangups},
                {"repeats", n.repeats},
                {"spikes", n.spikes},
                {"late_episodes", n.late_episodes},
                {"late_samples", n.late_samples},
                {"integrating", n.integrating},
                {"gravity_m_s2", n.gravity_m_s2},
                {"gravity_source", n.gravity_source},
                {"motion",
                 {{"moving", n.moving},
                  {"still_s", n.still_s},
                  {"moving_s", n.moving_s},
                  {"gaps", n.noise_gaps},
                  {"reference", n.noise_reference},
                  {"outside_reference", n.outside_reference}}},
                {"noise", noise_json(n)}});
  json alarms = json::array();
  for (const auto& a : n.alarms) alarms.push_back({{"alarm", a.rule}, {"active", a.active}, {"raised", a.raised}});
  j["alarms"] = alarms;
  if (status.final) j["final"] = true;
  return j.dump();
}

std::string alarm_event_json(const daemon::AlarmEvent& e) {
  return json{{"time_ns", e.time_ns}, {"node", e.node},   {"event", e.raised ? "alarm" : "alarm_cleared"},
              {"alarm", e.rule},      {"value", e.value}, {"threshold", e.threshold}}
      .dump();
}

JsonLinesSink::JsonLinesSink(const std::string& path) {
  if (path == "-") {
    stdout_ = stdout;
  } else {
    file_ = std::make_unique<logging::DurableLog>(path, 0);
  }
}

void JsonLinesSink::publish(const daemon::HostStatus& status) {
  std::string text;
  for (const NodeStatus& n : status.nodes) text += node_status_json(status, n) + "\n";
  for (const auto& e : status.events) text += alarm_event_json(e) + "\n";
  if (text.empty()) return;
  if (file_) {
    file_->append(text);
    file_->sync(0, true);
  } else {
    fmt::print(stdout_, "{}", text);
    std::fflush(stdout_);
  }
}

void JsonLinesSink::close() {
  if (file_) file_->close();
}

void LiveViewSink::publish(const daemon::HostStatus& status) {
  const std::vector<std::string> lines = daemon::live_view_lines(status);
  std::string out;
  if (lines_shown_ > 0) out += fmt::format("\x1b[{}A", lines_shown_);
  for (const std::string& line : lines) out += "\x1b[2K" + line + "\n";
  // Clear what a longer previous view left below.
  for (std::size_t i = lines.size(); i < lines_shown_; ++i) out += "\x1b[2K\n";
  if (lines_shown_ > lines.size()) out += fmt::format("\x1b[{}A", lines_shown_ - lines.size());
  lines_shown_ = lines.size();
  fmt::print(stderr, "{}", out);
}

void AlarmLogSink::publish(const daemon::HostStatus& status) {
  for (const auto& e : status.events) {
    fmt::print(stderr, "vimu host: node {}: {} {} (value {:.6g}, threshold {:.6g})\n", e.node, e.raised ? "ALARM" : "alarm cleared", e.rule,
               e.value, e.threshold);
  }
}

}  // namespace vimu::host::status
