// vimu pattern: write a deterministic test pattern as vimu frames (candump -L log, or a
// serial byte stream), for trying decoders and CAN tools before or without the emulator.
#include <stdio_ext.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>

#include <fmt/core.h>

#include "options/interface_name.hpp"
#include "options/cli.hpp"
#include "commands.hpp"
#include "node_options.hpp"
#include "profile_option.hpp"
#include "vimu/host/dataset/test_pattern.hpp"
#include "vimu/drivers/candump_log.hpp"
#include "vimu/drivers/text_file.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/fd.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::tools {

namespace {

struct PatternSettings {
  std::string profile{firmware::kDefaultProfileName};
  std::string encoding = "classic";
  std::uint64_t count = 600;
  std::uint16_t node = 0;
  std::uint16_t bus_base = protocol::kDefaultBusBaseId;
  std::string interface = "vcan0";
  std::string output = "-";
};

int run_pattern(const PatternSettings& settings) {
  const firmware::DeviceProfile& profile = *firmware::find_profile(settings.profile);
  const protocol::DeviceInfo info = firmware::device_info(profile, 0x5EED0001U);
  const auto node = static_cast<std::uint8_t>(settings.node);
  std::ofstream file;
  std::ostream* out = &std::cout;
  if (settings.output != "-") {
    file.open(settings.output, std::ios::binary);
    if (!file) throw std::runtime_error("cannot open " + settings.output + " for writing");
    out = &file;
  }
  constexpr std::int64_t kLogEpochNs = 1700000000LL * 1000000000LL;
  std::uint32_t info_counter = 0;
  auto emit = [&](const protocol::CanFrame& frame, std::int64_t time_ns) {
    if (settings.encoding == "serial") {
      std::uint8_t bytes[protocol::serial::kMaxWireBytes];
      const std::size_t size = protocol::serial::encode_packet(frame, bytes, sizeof bytes);
      out->write(reinterpret_cast<const char*>(bytes), static_cast<std::streamsize>(size));
    } else {
      *out << drivers::candump::format_line(kLogEpochNs + time_ns, settings.interface, frame) << '\n';
    }
  };
  const bool classic = settings.encoding == "classic";
  for (std::uint64_t index = 0; index < settings.count; ++index) {
    const protocol::SampleRecord sample = host::dataset::test_pattern_sample(index, profile.output_rate_hz);
    const auto time_ns = static_cast<std::int64_t>(sample.sensor_time_ns);
    // INFO at start and once a second, scheduled by sample count.
    if (index % profile.output_rate_hz == 0) {
      protocol::CanFrame frame;
      if (classic) {
        for (std::uint8_t page = 0; page < protocol::classic::kInfoPageCount; ++page) {
          protocol::classic::encode_info_page(info, page, static_cast<std::uint8_t>(info_counter++), settings.bus_base, node, frame);
          emit(frame, time_ns);
        }
      } else {
        protocol::fd::encode_info(info, info_counter++, settings.bus_base, node, frame);
        emit(frame, time_ns);
      }
    }
    if (classic) {
      protocol::classic::SampleFrames frames;
      protocol::classic::encode_sample(sample, settings.bus_base, node, frames);
      std::int64_t offset_ns = 0;
      for (const auto& frame : frames) emit(frame, time_ns + (offset_ns += 50000));
    } else {
      protocol::CanFrame frame;
      protocol::fd::encode_sample(sample, settings.bus_base, node, frame);
      emit(frame, time_ns + 50000);
    }
  }
  out->flush();
  if (!*out) {
    const int error = errno == EFBIG || errno == ENOSPC || errno == EIO ? errno : 0;
    const char delimiter = settings.encoding == "serial" ? '\0' : '\n';  // a COBS packet ends in 0
    if (file.is_open()) {
      file.close();
      drivers::cut_to_last_record(settings.output, delimiter);
    } else {
      __fpurge(stdout);
      drivers::cut_to_last_record(STDOUT_FILENO, delimiter);
      std::clearerr(stdout);  // cut here, by packet: the program's line-based cut must not follow
    }
    throw std::runtime_error("cannot write " + (settings.output == "-" ? std::string("the standard output") : settings.output) + ": " +
                             (error != 0 ? std::strerror(error) : "disk full or file-size limit"));
  }
  return kExitOk;
}

}  // namespace

Command add_pattern_command(cli::App& app) {
  auto settings = std::make_shared<PatternSettings>();
  cli::App* command = app.add_subcommand(
      "pattern", "Write a deterministic test pattern of vimu frames: a candump -L log (classic, fd) or a serial byte stream");
  add_profile_option(*command, settings->profile, "device profile announced in INFO")->capture_default_str();
  command->add_option("--encoding", settings->encoding, "classic | fd | serial")
      ->check(cli::IsMember({"classic", "fd", "serial"}))
      ->capture_default_str();
  add_number_option(*command, "-n,--count", settings->count, "number of samples", {std::uint64_t{0}, std::uint64_t{100000000}})
      ->capture_default_str();
  add_number_option(*command, "--node", settings->node, "node id", {std::uint16_t{0}, std::uint16_t{15}})->capture_default_str();
  add_bus_base_option(*command, settings->bus_base);
  command->add_option("--interface", settings->interface, "interface name written in the log")
      ->check([](const std::string& name) { return interface_name_problem(name); })
      ->capture_default_str();
  command->add_option("-o,--output", settings->output, "output file, - for stdout")->capture_default_str();
  return {command, [settings]() { return run_pattern(*settings); }};
}

}  // namespace vimu::tools
