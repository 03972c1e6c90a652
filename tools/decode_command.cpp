// vimu decode: candump -L log lines, bare cansend-style frames, or a serial byte stream in;
// verified samples in SI units out, with every frame's verdict counted.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/core.h>
#include <fmt/ostream.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "vimu/host/io/path_guard.hpp"
#include "node_options.hpp"
#include "profile_option.hpp"
#include "vimu/host/io/input_file.hpp"
#include "vimu/drivers/candump_log.hpp"
#include "vimu/drivers/text_file.hpp"
#include "vimu/host/text/line_reader.hpp"
#include "vimu/host/bus_decoder.hpp"
#include "vimu/protocol/frame_formats.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::tools {
namespace {

struct DecodeSettings {
  std::string input = "-";
  bool serial = false;
  std::string format = "text";
  std::string profile;
  std::string nodes = "0-15";
  std::uint16_t bus_base = protocol::kDefaultBusBaseId;
  std::string summary_json;
  bool quiet = false;
};

void print_sample(std::FILE* out, const std::string& format, const host::DecodedSample& sample) {
  const host::ImuSampleSi& si = sample.si;
  const char* link = protocol::frame_format(sample.resolution == host::WireResolution::Classic16 ? protocol::FrameFormat::Classic
                                                                                                 : protocol::FrameFormat::Fd)
                         .name;
  if (format == "csv") {
    fmt::print(out, "{},{},{},{:.9f},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{}\n", sample.node, link, si.counter,
               si.sensor_time_s, si.gyro_rad_s.x(), si.gyro_rad_s.y(), si.gyro_rad_s.z(), si.accel_m_s2.x(), si.accel_m_s2.y(),
               si.accel_m_s2.z(), si.temperature_degc, si.status, sample.epoch);
    return;
  }
  fmt::print(out,
             "node {:2} {:7} #{:<10} e{} t={:12.6f} s  gyro [{:+9.5f} {:+9.5f} {:+9.5f}] rad/s  "
             "accel [{:+9.4f} {:+9.4f} {:+9.4f}] m/s^2  {:6.2f} degC  status 0x{:X}\n",
             sample.node, link, si.counter, sample.epoch, si.sensor_time_s, si.gyro_rad_s.x(), si.gyro_rad_s.y(), si.gyro_rad_s.z(),
             si.accel_m_s2.x(), si.accel_m_s2.y(), si.accel_m_s2.z(), si.temperature_degc, si.status);
}

nlohmann::ordered_json counters_json(const host::stream::StreamGuard& guard) {
  const protocol::ReceiverCounters& counters = guard.counters();
  nlohmann::ordered_json frames = nlohmann::ordered_json::object();
  for (std::uint8_t verdict = 0; verdict < protocol::kFrameVerdictCount; ++verdict) {
    frames[protocol::frame_verdict_name(static_cast<protocol::FrameVerdict>(verdict))] = counters.frames[verdict];
  }
  nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
  for (std::size_t r = 0; r < host::stream::kImplausibleReasonCount; ++r) {
    reasons[host::stream::implausible_reason_name(static_cast<host::stream::ImplausibleReason>(r))] = guard.implausible_reasons()[r];
  }
  return {{"frames", frames},
          {"implausible", reasons},
          {"samples_complete", counters.samples_complete},
          {"samples_incomplete", counters.samples_incomplete},
          {"samples_lost", counters.samples_lost},
          {"startup_partial", counters.startup_partial},
          {"resyncs", counters.resyncs},
          {"restarts", counters.restarts},
          {"info_changes", counters.info_changes},
          {"state", host::stream::guard_state_name(guard.state())}};
}

void print_counters(const char* link, std::uint8_t node, const host::stream::StreamGuard& guard) {
  const protocol::ReceiverCounters& counters = guard.counters();
  std::string problems;
  for (std::uint8_t verdict = 1; verdict < protocol::kFrameVerdictCount; ++verdict) {
    if (counters.frames[verdict] != 0) {
      problems +=
          fmt::format(" {} {}", protocol::frame_verdict_name(static_cast<protocol::FrameVerdict>(verdict)), counters.frames[verdict]);
    }
  }
  std::string events;
  if (counters.restarts != 0) events += fmt::format(", {} restart{}", counters.restarts, counters.restarts == 1 ? "" : "s");
  if (counters.resyncs != 0) events += fmt::format(", {} resync{}", counters.resyncs, counters.resyncs == 1 ? "" : "s");
  fmt::print(stderr, "node {} {}: {} samples, {} incomplete, {} lost{}; frames accepted {}{}{}\n", node, link, counters.samples_complete,
             counters.samples_incomplete, counters.samples_lost, events, counters.frames_with(protocol::FrameVerdict::Accepted),
             problems.empty() ? "" : ", rejected:", problems);
  if (const protocol::DeviceInfo* info = guard.info(); info != nullptr && info->protocol_version != protocol::kProtocolVersion) {
    fmt::print(stderr, "node {} {}: its INFO says wire protocol version {}; this vimu reads version {} (protocol/README.md)\n", node, link,
               info->protocol_version, protocol::kProtocolVersion);
  }
}

// The serial stream's frames into the decoder; its counters, an unterminated tail as discarded.
protocol::serial::DecoderCounters read_serial(std::istream& in, host::BusDecoder& decoder) {
  protocol::serial::Decoder serial;
  protocol::CanFrame frame;
  // Byte by byte: a block read (istream::read) loses the whole block when a pty hangs up in it.
  char byte = 0;
  while (in.get(byte)) {
    if (serial.push(static_cast<std::uint8_t>(byte), frame)) decoder.push(frame);
  }
  protocol::serial::DecoderCounters counters = serial.counters();
  counters.cobs.bytes_discarded += serial.pending();
  return counters;
}

// A candump log's frames into the decoder; false (after naming the line) on a malformed line.
bool read_candump(std::istream& in, const std::string& name, host::BusDecoder& decoder, drivers::candump::LineCounts& lines) {
  host::text::LineReader reader(in, name, drivers::candump::kMaxLineBytes);
  std::string_view line;
  drivers::candump::LogLine parsed;
  try {
    while (reader.next_line(line)) {
      const drivers::candump::ParseError error = drivers::candump::parse_line(line, parsed);
      const bool data = drivers::candump::count_line(error, parsed, lines);
      if (error != drivers::candump::ParseError::None && error != drivers::candump::ParseError::Empty) {
        fmt::print(stderr, "vimu decode: {}{}: '{}'\n", reader.where(), drivers::candump::describe(error),
                   drivers::candump::printable_excerpt(line));
        return false;
      }
      if (data) decoder.push(parsed.frame, parsed.timestamp_ns);
    }
  } catch (const host::text::TextError& error) {
    fmt::print(stderr, "vimu decode: {}\n", error.what());
    return false;
  }
  lines.torn_lines = reader.torn_lines();
  if (lines.torn_lines > 0) fmt::print(stderr, "vimu decode: {}\n", reader.torn_note());
  if (in.bad()) throw std::runtime_error("read error on " + name);
  return true;
}

// Per node and link: counters on stderr and in the summary JSON.
nlohmann::ordered_json node_reports(const host::BusDecoder& decoder) {
  nlohmann::ordered_json nodes = nlohmann::ordered_json::object();
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    if (!protocol::node_in_mask(decoder.active_nodes(), node)) continue;
    nlohmann::ordered_json report = nlohmann::ordered_json::object();
    for (const protocol::FrameFormatRow& row : protocol::kFrameFormats) {
      const auto& guard = decoder.guard(node, row.format);
      if (guard.counters().total_frames() != 0) print_counters(row.name, node, guard);
      report[row.name] = counters_json(guard);
    }
    if (decoder.samples_without_scale(node) != 0) {
      fmt::print(stderr, "node {}: {} samples arrived before any INFO frame and were not decoded; pass --profile\n", node,
                 decoder.samples_without_scale(node));
    }
    report["samples_without_scale"] = decoder.samples_without_scale(node);
    nodes[std::to_string(node)] = report;
  }
  return nodes;
}

// The link's own counters (log lines, serial packets) on stderr where they lost something, and in the JSON.
void add_link_report(nlohmann::ordered_json& report, const std::string& name, const drivers::candump::LineCounts& lines,
                     const std::optional<protocol::serial::DecoderCounters>& serial) {
  report["torn_lines"] = lines.torn_lines;
  report["lines"] = {{"data_frames", lines.data_frames},     {"fd_frames", lines.fd_frames},       {"fd_error_state", lines.fd_error_state},
                     {"remote_frames", lines.remote_frames}, {"error_frames", lines.error_frames}, {"blank", lines.blank_lines}};
  if (lines.remote_frames + lines.error_frames != 0) {
    fmt::print(stderr, "{}: {} remote (RTR) and {} error frames counted, not decoded\n", name, lines.remote_frames, lines.error_frames);
  }
  if (!serial) return;
  report["serial"] = {{"packets", serial->cobs.packets},
                      {"bytes_discarded", serial->cobs.bytes_discarded},
                      {"oversize", serial->cobs.oversize},
                      {"malformed", serial->cobs.malformed},
                      {"bad_packet_length", serial->bad_packet_length}};
  if (serial->cobs.bytes_discarded != 0) {
    fmt::print(stderr, "serial: {} bytes discarded while resynchronizing ({} oversize, {} malformed packets)\n",
               serial->cobs.bytes_discarded, serial->cobs.oversize, serial->cobs.malformed);
  }
}

// Nothing of the selected nodes in the input: said, with what was there instead, and exit 1.
int say_nothing_decoded(const std::string& name, const DecodeSettings& settings, const host::BusDecoder& decoder,
                        const drivers::candump::LineCounts& lines, const std::optional<protocol::serial::DecoderCounters>& serial) {
  if (serial && serial->cobs.packets == 0) {
    fmt::print(stderr, "{}: no serial packets (COBS, zero-delimited) in the input\n", name);
  } else if (!serial && lines.data_frames + lines.fd_frames == 0) {
    fmt::print(stderr, "{}: no CAN frames in the input\n", name);
  } else {
    fmt::print(stderr, "{}: no frames of the selected nodes (--nodes {}, --bus-base {:#x}); {} frames with other ids\n", name,
               settings.nodes, settings.bus_base, decoder.foreign_frames());
  }
  return kExitFailure;
}

int run_decode(const DecodeSettings& settings) {
  host::io::refuse_outputs_over_inputs({{"the input", settings.input}}, {{"--summary-json", settings.summary_json}});
  host::BusDecoder::Options options;
  options.bus_base = settings.bus_base;
  options.node_mask = parse_node_list(settings.nodes);
  if (!settings.profile.empty()) {
    options.fallback_info = firmware::device_info(*firmware::find_profile(settings.profile), 0);
  }
  std::FILE* out = stdout;
  if (settings.format == "csv") {
    fmt::print(out,
               "node,link,counter,sensor_time_s,gyro_x_rad_s,gyro_y_rad_s,gyro_z_rad_s,accel_x_m_s2,accel_y_m_s2,"
               "accel_z_m_s2,temperature_degc,status,epoch\n");
  }
  std::uint64_t decoded = 0;
  host::BusDecoder decoder(options, [&](const host::DecodedSample& sample) {
    ++decoded;
    if (!settings.quiet) print_sample(out, settings.format, sample);
  });

  std::optional<host::io::InputFile> file;
  std::istream* in = &std::cin;
  if (settings.input != "-") {
    file.emplace(settings.input, "decode", settings.serial);  // a serial stream may come from a tty or pty
    in = &file->stream();
  }
  const std::string name = settings.input == "-" ? "<stdin>" : settings.input;
  std::optional<protocol::serial::DecoderCounters> serial_counters;
  drivers::candump::LineCounts lines;
  if (settings.serial) {
    serial_counters = read_serial(*in, decoder);
  } else if (!read_candump(*in, name, decoder, lines)) {
    return kExitFailure;
  }
  decoder.finish();
  std::fflush(out);

  nlohmann::ordered_json report = {{"nodes", node_reports(decoder)}};
  report["foreign_frames"] = decoder.foreign_frames();
  add_link_report(report, name, lines, serial_counters);
  if (!settings.summary_json.empty()) {
    drivers::write_text_file(settings.summary_json, report.dump(2) + "\n");
  }
  if (report["nodes"].empty()) return say_nothing_decoded(name, settings, decoder, lines, serial_counters);
  if (decoded == 0) {
    fmt::print(stderr, "{}: frames of the selected nodes, but no sample decoded from them (the counts above say why)\n", name);
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

Command add_decode_command(cli::App& app) {
  auto settings = std::make_shared<DecodeSettings>();
  cli::App* command =
      app.add_subcommand("decode",
                         "Decode vimu frames from a candump -L log, bare ID#DATA lines, or (--serial) a COBS byte stream, and print "
                         "verified samples in SI units; per-node frame verdicts go to stderr");
  command->add_option("input", settings->input, "input file, - for stdin")->capture_default_str();
  command->add_flag("--serial", settings->serial, "input is a serial byte stream (COBS packets), not log lines");
  command->add_option("--format", settings->format, "text | csv")->check(cli::IsMember({"text", "csv"}))->capture_default_str();
  add_profile_option(*command, settings->profile,
                     "scales to use until a node's INFO frame arrives (without it, such samples are counted, not decoded)");
  add_nodes_option(*command, settings->nodes, "nodes to decode");
  add_bus_base_option(*command, settings->bus_base);
  command->add_option("--summary-json", settings->summary_json, "write the per-node counters as JSON to this file");
  command->add_flag("-q,--quiet", settings->quiet, "print no samples, only the summary");
  return {command, [settings]() { return run_decode(*settings); }};
}

}  // namespace vimu::tools
