#include "vimu/host/daemon/status_text.hpp"

#include <cmath>
#include <functional>

#include "vimu/host/text/number_format.hpp"

namespace vimu::host::daemon {
namespace {

using text::append_general;

std::string escape_label(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

// One metric family: its HELP and TYPE lines, then its samples.
class Family {
 public:
  Family(std::string& out, const char* name, const char* type, const char* help) : out_(out), name_(name) {
    out_ += "# HELP ";
    out_ += name;
    out_ += ' ';
    out_ += help;
    out_ += "\n# TYPE ";
    out_ += name;
    out_ += ' ';
    out_ += type;
    out_ += '\n';
  }
  void sample(const std::string& labels, double value) {
    out_ += name_;
    if (!labels.empty()) out_ += "{" + labels + "}";
    out_ += ' ';
    if (std::isnan(value)) {
      out_ += "NaN";
    } else if (std::isinf(value)) {
      out_ += value > 0 ? "+Inf" : "-Inf";
    } else {
      append_general(out_, value, 12);
    }
    out_ += '\n';
  }

 private:
  std::string& out_;
  const char* name_;
};

std::string node_label(const NodeStatus& n) { return "node=\"" + std::to_string(n.node) + "\""; }
std::string axis_label(const NodeStatus& n, std::size_t c) { return node_label(n) + ",axis=\"" + kChannelNames[c] + "\""; }

void per_node(std::string& out, const HostStatus& s, const char* name, const char* type, const char* help,
              const std::function<double(const NodeStatus&)>& value) {
  Family f(out, name, type, help);
  for (const NodeStatus& n : s.nodes) f.sample(node_label(n), value(n));
}

void per_axis(std::string& out, const HostStatus& s, const char* name, const char* type, const char* help,
              const std::function<double(const NodeStatus&, std::size_t)>& value) {
  Family f(out, name, type, help);
  for (const NodeStatus& n : s.nodes) {
    for (std::size_t c = 0; c < kChannels; ++c) f.sample(axis_label(n, c), value(n, c));
  }
}

// A noise term of gyro or accel channels, only where identified.
void noise_family(std::string& out, const HostStatus& s, bool gyro, const char* name, const char* help,
                  const std::function<const TermStatus&(const ChannelNoise&)>& term) {
  Family f(out, name, "gauge", help);
  for (const NodeStatus& n : s.nodes) {
    if (!n.noise_fitted) continue;
    for (std::size_t c = 0; c < kChannels; ++c) {
      if (channel_is_gyro(c) != gyro) continue;
      const TermStatus& t = term(n.noise[c]);
      if (t.identified) f.sample(axis_label(n, c) + ",source=\"" + t.source + "\"", t.estimate);
    }
  }
}

void counters(std::string& out, const HostStatus& s) {
  per_node(out, s, "vimu_samples_total", "counter", "Samples delivered (verified).",
           [](const NodeStatus& n) { return static_cast<double>(n.samples); });
  per_node(out, s, "vimu_samples_lost_total", "counter", "Sample numbers of which no frame was accepted.",
           [](const NodeStatus& n) { return static_cast<double>(n.lost); });
  per_node(out, s, "vimu_samples_incomplete_total", "counter", "Samples of which some frames were rejected or missing.",
           [](const NodeStatus& n) { return static_cast<double>(n.incomplete); });
  {
    Family f(out, "vimu_frames_rejected_total", "counter", "Frames rejected, by reason.");
    for (const NodeStatus& n : s.nodes) {
      const std::pair<const char*, std::uint64_t> reasons[] = {
          {"corrupted", n.corrupted},   {"misrouted", n.misrouted},     {"bad_length", n.bad_length},
          {"bad_layout", n.bad_layout}, {"duplicate", n.duplicate},     {"stale", n.stale},
          {"reordered", n.reordered},   {"implausible", n.implausible}, {"unverified", n.unverified}};
      for (const auto& [reason, count] : reasons) {
        f.sample(node_label(n) + ",reason=\"" + reason + "\"", static_cast<double>(count));
      }
    }
  }
  per_node(out, s, "vimu_stream_restarts_total", "counter", "Sender restarts (counter and sensor time went back).",
           [](const NodeStatus& n) { return static_cast<double>(n.restarts); });
  per_node(out, s, "vimu_stream_resyncs_total", "counter", "Stream jumps where counter and sensor time disagreed.",
           [](const NodeStatus& n) { return static_cast<double>(n.resyncs); });
  per_node(out, s, "vimu_samples_without_scale_total", "counter", "Samples that arrived before any INFO (not decoded).",
           [](const NodeStatus& n) { return static_cast<double>(n.samples_without_scale); });
}

void clock_and_checks(std::string& out, const HostStatus& s) {
  per_node(out, s, "vimu_clock_valid", "gauge", "1 when the drift's 95 % interval is within the stated bound.",
           [](const NodeStatus& n) { return n.clock_valid ? 1.0 : 0.0; });
  {
    Family f(out, "vimu_clock_drift_ratio", "gauge", "Sensor clock rate error against the host clock (valid estimates only).");
    for (const NodeStatus& n : s.nodes) {
      if (n.clock_valid) f.sample(node_label(n), n.drift_ppm * 1e-6);
    }
  }
  per_node(out, s, "vimu_clock_receive_steps_total", "counter", "Receive-clock steps detected (taken out of host times).",
           [](const NodeStatus& n) { return static_cast<double>(n.receive_steps); });
  per_node(out, s, "vimu_clock_burst_samples_total", "counter", "Samples that arrived faster than real time (backlog).",
           [](const NodeStatus& n) { return static_cast<double>(n.burst_samples); });
  per_node(out, s, "vimu_receive_latency_above_minimum_p99_seconds", "gauge",
           "99th percentile of receive time minus host time (delay above the minimum).",
           [](const NodeStatus& n) { return n.latency_above_minimum_p99_us * 1e-6; });
  per_axis(out, s, "vimu_repeated_values_total", "counter", "Exact repeats of an axis value (a stuck axis).",
           [](const NodeStatus& n, std::size_t c) { return static_cast<double>(n.repeats[c]); });
  per_axis(out, s, "vimu_spikes_total", "counter", "One-sample outliers of an axis.",
           [](const NodeStatus& n, std::size_t c) { return static_cast<double>(n.spikes[c]); });
  per_node(out, s, "vimu_late_episodes_total", "counter", "Runs of samples received late against the clock model.",
           [](const NodeStatus& n) { return static_cast<double>(n.late_episodes); });
}

void motion(std::string& out, const HostStatus& s) {
  per_node(out, s, "vimu_moving", "gauge", "1 while the node moves (the latest decided block), 0 while still.",
           [](const NodeStatus& n) { return n.moving ? 1.0 : 0.0; });
  per_node(out, s, "vimu_still_seconds_total", "counter", "Time found still: the noise fit's data (without a reference).",
           [](const NodeStatus& n) { return n.still_s; });
  per_node(out, s, "vimu_moving_seconds_total", "counter", "Time found moving (or in still runs too short to use).",
           [](const NodeStatus& n) { return n.moving_s; });
  Family f(out, "vimu_noise_identified", "gauge",
           "1 when a noise term (N, K, B) is identified, by the estimate it comes from (still, moving, reference).");
  for (const NodeStatus& n : s.nodes) {
    for (std::size_t c = 0; c < kChannels; ++c) {
      const std::pair<const char*, const TermStatus*> terms[] = {
          {"N", &n.noise[c].white}, {"K", &n.noise[c].random_walk}, {"B", &n.noise[c].bias_instability}};
      for (const auto& [name, t] : terms) {
        f.sample(axis_label(n, c) + ",term=\"" + name + "\",source=\"" + t->source + "\"", t->identified ? 1.0 : 0.0);
      }
    }
  }
}

void noise(std::string& out, const HostStatus& s) {
  auto white = [](const ChannelNoise& n) -> const TermStatus& { return n.white; };
  auto walk = [](const ChannelNoise& n) -> const TermStatus& { return n.random_walk; };
  auto instability = [](const ChannelNoise& n) -> const TermStatus& { return n.bias_instability; };
  noise_family(out, s, true, "vimu_gyro_white_noise_radians_per_sqrt_second",
               "Gyro white noise density N (rad/s/sqrt(Hz)), identified only.", white);
  noise_family(out, s, true, "vimu_gyro_random_walk_radians_per_second_sqrt_second",
               "Gyro bias random walk K (rad/s^2/sqrt(Hz)), identified only.", walk);
  noise_family(out, s, true, "vimu_gyro_bias_instability_radians_per_second", "Gyro bias instability B (rad/s), identified only.",
               instability);
  noise_family(out, s, false, "vimu_accel_white_noise_meters_per_second_sqrt_second",
               "Accelerometer white noise density N (m/s^2/sqrt(Hz)), identified only.", white);
  noise_family(out, s, false, "vimu_accel_random_walk_meters_per_second_squared_sqrt_second",
               "Accelerometer bias random walk K (m/s^3/sqrt(Hz)), identified only.", walk);
  noise_family(out, s, false, "vimu_accel_bias_instability_meters_per_second_squared",
               "Accelerometer bias instability B (m/s^2), identified only.", instability);
}

void alarms_and_link(std::string& out, const HostStatus& s) {
  {
    Family f(out, "vimu_alarm_active", "gauge", "1 while the alarm holds for the node.");
    for (const NodeStatus& n : s.nodes) {
      for (const AlarmState& a : n.alarms) f.sample(node_label(n) + ",alarm=\"" + escape_label(a.rule) + "\"", a.active ? 1 : 0);
    }
  }
  {
    Family f(out, "vimu_alarm_raised_total", "counter", "Times the alarm was raised for the node.");
    for (const NodeStatus& n : s.nodes) {
      for (const AlarmState& a : n.alarms)
        f.sample(node_label(n) + ",alarm=\"" + escape_label(a.rule) + "\"", static_cast<double>(a.raised));
    }
  }
  Family(out, "vimu_frames_total", "counter", "Frames received from the link.").sample("", static_cast<double>(s.frames));
  Family(out, "vimu_link_reconnects_total", "counter", "Reconnections of the link.").sample("", static_cast<double>(s.link.reconnects));
  Family(out, "vimu_link_hangups_total", "counter", "Hang-ups of a serial link.").sample("", static_cast<double>(s.link.hangups));
  Family(out, "vimu_link_error_frames_total", "counter", "CAN error frames.").sample("", static_cast<double>(s.link.error_frames));
  Family(out, "vimu_link_remote_frames_total", "counter", "CAN remote (RTR) frames: no data, not decoded.")
      .sample("", static_cast<double>(s.link.remote_frames));
}

std::string show_term(const TermStatus& t) {
  std::string out;
  if (t.identified) {
    append_general(out, t.estimate, 3);
    out += " [";
    append_general(out, t.low, 3);
    out += ", ";
    append_general(out, t.high, 3);
    out += "]";
  } else if (!std::isnan(t.high)) {
    out = "< ";
    append_general(out, t.high, 3);
    out += " (not identified)";
  } else {
    out = "not identified";
  }
  out.resize(std::max<std::size_t>(out.size(), 30), ' ');
  return out;
}

}  // namespace

std::string prometheus_text(const HostStatus& status) {
  std::string out;
  counters(out, status);
  clock_and_checks(out, status);
  motion(out, status);
  noise(out, status);
  alarms_and_link(out, status);
  return out;
}

std::vector<std::string> live_view_lines(const HostStatus& status) {
  std::vector<std::string> lines;
  for (const NodeStatus& n : status.nodes) {
    std::string line = "node " + std::to_string(n.node) + " [" + n.stream_state + "]: " + std::to_string(n.samples) + " samples, ";
    append_general(line, sample_rate_hz(n), 4);
    line += " Hz, lost " + std::to_string(n.lost) + ", incomplete " + std::to_string(n.incomplete) + ", CRC failures " +
            std::to_string(n.corrupted) + ", misrouted " + std::to_string(n.misrouted) + ", implausible " + std::to_string(n.implausible) +
            ", duplicate " + std::to_string(n.duplicate) + ", reordered " + std::to_string(n.reordered) + ", stale " +
            std::to_string(n.stale) + ", restarts " + std::to_string(n.restarts);
    lines.push_back(line);
    line = "  clock ";
    if (n.clock_valid) {
      line += "drift ";
      if (n.drift_ppm >= 0) line += '+';
      append_general(line, n.drift_ppm, 5);
      line += " +- ";
      append_general(line, n.drift_half_width_ppm, 2);
      line += " ppm";
    } else {
      line += "(estimating)";
    }
    line += ", receive steps " + std::to_string(n.receive_steps) + ", latency above minimum p99 ";
    append_general(line, n.latency_above_minimum_p99_us, 4);
    line += " us";
    for (const AlarmState& a : n.alarms) {
      if (a.active) line += ", ALARM " + a.rule;
    }
    lines.push_back(line);
    line = n.noise_reference ? "  noise of the residual against the reference" : n.moving ? "  MOVING" : "  still";
    line += ": still ";
    append_general(line, n.still_s, 5);
    line += " s, moving ";
    append_general(line, n.moving_s, 5);
    line += " s, gaps " + std::to_string(n.noise_gaps);
    lines.push_back(line);
    if (!n.noise_fitted) continue;
    for (std::size_t c = 0; c < kChannels; ++c) {
      std::string name = kChannelNames[c];
      name.resize(8, ' ');
      lines.push_back("  " + name + " N " + show_term(n.noise[c].white) + " (" + n.noise[c].white.source + ") K " +
                      show_term(n.noise[c].random_walk) + " B " + show_term(n.noise[c].bias_instability));
    }
  }
  return lines;
}

}  // namespace vimu::host::daemon
