#pragma once
// Reader for tests/golden/golden_frames.txt (written by tests/golden/make_golden.py, an
// independent Python implementation of the byte tables).
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/sample.hpp"

namespace vimu::test {

struct GoldenSample {
  std::string name;
  std::uint8_t node = 0;
  std::uint16_t bus_base = 0;
  protocol::SampleRecord sample;
  std::vector<std::uint8_t> rate, accel, time, fd, serial;
};

struct GoldenInfo {
  std::string name;
  std::uint8_t node = 0;
  std::uint16_t bus_base = 0;
  std::uint32_t info_counter = 0;
  protocol::DeviceInfo info;
  std::vector<std::vector<std::uint8_t>> pages;
  std::vector<std::uint8_t> fd, serial;
};

inline std::vector<std::uint8_t> parse_hex(const std::string& hex) {
  if (hex.size() % 2 != 0) throw std::runtime_error("odd hex: " + hex);
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < hex.size(); i += 2) bytes.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return bytes;
}

inline std::map<std::string, std::string> parse_fields(std::istringstream& in) {
  std::map<std::string, std::string> fields;
  std::string token;
  while (in >> token) {
    const auto eq = token.find('=');
    fields[token.substr(0, eq)] = token.substr(eq + 1);
  }
  return fields;
}

inline std::vector<long long> parse_list(const std::string& text) {
  std::vector<long long> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) values.push_back(std::stoll(item));
  return values;
}

struct GoldenFile {
  std::vector<GoldenSample> samples;
  std::vector<GoldenInfo> infos;
};

// One "sample NAME key=value ..." line after its tag.
inline GoldenSample parse_golden_sample(std::istringstream& in) {
  GoldenSample g;
  in >> g.name;
  auto f = parse_fields(in);
  g.node = static_cast<std::uint8_t>(std::stoul(f["node"]));
  g.bus_base = static_cast<std::uint16_t>(std::stoul(f["bus_base"]));
  g.sample.counter = static_cast<std::uint32_t>(std::stoull(f["counter"]));
  g.sample.sensor_time_ns = std::stoull(f["time_ns"]);
  const auto gyro = parse_list(f["gyro"]);
  const auto accel = parse_list(f["accel"]);
  for (std::size_t i = 0; i < 3; ++i) {
    g.sample.gyro_fs_q31[i] = static_cast<std::int32_t>(gyro[i]);
    g.sample.accel_fs_q31[i] = static_cast<std::int32_t>(accel[i]);
  }
  g.sample.temperature_degc_q8 = static_cast<std::int16_t>(std::stoi(f["temp_q8"]));
  g.sample.status = static_cast<std::uint8_t>(std::stoul(f["status"]));
  return g;
}

inline GoldenFile load_golden() {
  std::ifstream file(VIMU_GOLDEN_FILE);
  if (!file) throw std::runtime_error("cannot open " VIMU_GOLDEN_FILE);
  GoldenFile golden;
  std::string line;
  enum { None, Sample, Info } current = None;
  while (std::getline(file, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "sample") {
      golden.samples.push_back(parse_golden_sample(in));
      current = Sample;
    } else if (tag == "info") {
      GoldenInfo g;
      in >> g.name;
      auto f = parse_fields(in);
      g.node = static_cast<std::uint8_t>(std::stoul(f["node"]));
      g.bus_base = static_cast<std::uint16_t>(std::stoul(f["bus_base"]));
      g.info_counter = static_cast<std::uint32_t>(std::stoul(f["info_counter"]));
      g.info.protocol_version = static_cast<std::uint8_t>(std::stoul(f["protocol"]));
      g.info.profile_id = static_cast<std::uint8_t>(std::stoul(f["profile"]));
      g.info.output_rate_hz = static_cast<std::uint16_t>(std::stoul(f["rate_hz"]));
      g.info.gyro_full_scale_dps = static_cast<std::uint16_t>(std::stoul(f["gyro_dps"]));
      g.info.accel_full_scale_g = static_cast<std::uint8_t>(std::stoul(f["accel_g"]));
      const std::string fw = f["fw"];
      g.info.firmware_major = static_cast<std::uint8_t>(std::stoul(fw.substr(0, fw.find('.'))));
      g.info.firmware_minor = static_cast<std::uint8_t>(std::stoul(fw.substr(fw.find('.') + 1)));
      g.info.config_hash = static_cast<std::uint32_t>(std::stoul(f["config_hash"]));
      golden.infos.push_back(g);
      current = Info;
    } else {
      std::string hex;
      in >> hex;
      const auto bytes = parse_hex(hex);
      if (current == Sample) {
        auto& g = golden.samples.back();
        if (tag == "rate")
          g.rate = bytes;
        else if (tag == "accel")
          g.accel = bytes;
        else if (tag == "time")
          g.time = bytes;
        else if (tag == "fd")
          g.fd = bytes;
        else if (tag == "serial")
          g.serial = bytes;
        else
          throw std::runtime_error("unknown golden tag " + tag);
      } else if (current == Info) {
        auto& g = golden.infos.back();
        if (tag == "info_page")
          g.pages.push_back(bytes);
        else if (tag == "fd")
          g.fd = bytes;
        else if (tag == "serial")
          g.serial = bytes;
        else
          throw std::runtime_error("unknown golden tag " + tag);
      }
    }
  }
  if (golden.samples.empty() || golden.infos.empty()) throw std::runtime_error("golden file has no vectors");
  return golden;
}

inline std::vector<std::uint8_t> frame_bytes(const protocol::CanFrame& frame) {
  return {frame.data.begin(), frame.data.begin() + frame.length};
}

inline protocol::CanFrame make_frame(std::uint32_t id, const std::vector<std::uint8_t>& bytes, protocol::FrameFormat format) {
  protocol::CanFrame frame;
  frame.id = id;
  frame.format = format;
  frame.fd_flags = format == protocol::FrameFormat::Fd ? protocol::kFdFlagBitRateSwitch : 0;
  frame.length = static_cast<std::uint8_t>(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) frame.data[i] = bytes[i];
  return frame;
}

}  // namespace vimu::test
