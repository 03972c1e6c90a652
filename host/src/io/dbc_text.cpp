#include "vimu/host/io/dbc_text.hpp"

#include <cmath>

#include <fmt/format.h>

#include "vimu/host/units.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/classic_signals.hpp"
#include "vimu/protocol/fd_signals.hpp"

namespace vimu::host::io {
namespace {

using protocol::FrameKind;
using protocol::classic::SignalScale;
using protocol::classic::SignalSpec;

double signal_factor(const SignalSpec& spec, const protocol::DeviceInfo& info) {
  switch (spec.scale) {
    case SignalScale::Raw:
      return 1.0;
    case SignalScale::GyroLsb:
      return gyro_lsb_rad_s(info, 16);
    case SignalScale::AccelLsb:
      return accel_lsb_m_s2(info, 16);
    case SignalScale::TemperatureLsb:
      return 1.0 / 16.0;
    case SignalScale::Microseconds:
      return 1e-6;
    case SignalScale::GyroFdLsb:
      return gyro_lsb_rad_s(info, 32);
    case SignalScale::AccelFdLsb:
      return accel_lsb_m_s2(info, 32);
    case SignalScale::TemperatureFdLsb:
      return 1.0 / 256.0;
    case SignalScale::Nanoseconds:
      return 1e-9;
  }
  return 1.0;
}

std::string message_name(std::uint8_t node, FrameKind kind) { return fmt::format("VIMU{}_{}", node, protocol::frame_kind_name(kind)); }

std::string mux_marker(const SignalSpec& spec) {
  if (spec.mux_page == protocol::classic::kMultiplexor) return " M";
  if (spec.mux_page >= 0) return fmt::format(" m{}", spec.mux_page);
  return "";
}

// Shortest decimal that reads back as the same double (fmt's default).
std::string number(double value) { return fmt::format("{}", value); }

// The text of one DBC file in the making: messages, and the sections that follow them.
struct DbcText {
  std::string messages, comments, attributes, values;
};

// One message (BO_) and its signals, with their comments, value tables and attributes.
template <std::size_t N>
void add_message(DbcText& dbc, std::uint16_t id, std::uint8_t node, FrameKind kind, std::uint8_t length, const SignalSpec (&signals)[N],
                 const protocol::DeviceInfo& info, long cycle_ms, bool fd) {
  dbc.messages += fmt::format("BO_ {} {}: {} VIMU{}\n", id, message_name(node, kind), length, node);
  for (const SignalSpec& spec : signals) {
    if (spec.kind != kind) continue;
    const double factor = signal_factor(spec, info);
    // Limits in double: a 64-bit signal's range does not fit int64 arithmetic.
    const double half = std::ldexp(1.0, spec.bit_length - 1);
    const double raw_min = spec.is_signed ? -half : 0.0;
    const double raw_max = spec.is_signed ? half - 1 : 2 * half - 1;
    dbc.messages +=
        fmt::format(" SG_ {}{} : {}|{}@1{} ({},0) [{}|{}] \"{}\" HOST\n", spec.name, mux_marker(spec), spec.start_bit, spec.bit_length,
                    spec.is_signed ? '-' : '+', number(factor), number(raw_min * factor), number(raw_max * factor), spec.unit);
    dbc.comments += fmt::format("CM_ SG_ {} {} \"{}\";\n", id, spec.name, spec.comment);
    if (!spec.value_table.empty()) dbc.values += fmt::format("VAL_ {} {} {} ;\n", id, spec.name, spec.value_table);
  }
  dbc.messages += "\n";
  dbc.attributes += fmt::format("BA_ \"GenMsgCycleTime\" BO_ {} {};\n", id, cycle_ms);
  if (fd) dbc.attributes += fmt::format("BA_ \"VFrameFormat\" BO_ {} 14;\n", id);  // StandardCAN_FD
}

}  // namespace

std::string dbc_text(const protocol::DeviceInfo& info, std::string_view profile_name, std::string_view description,
                     const DbcOptions& options) {
  std::string out;
  out += fmt::format("VERSION \"vimu protocol {} profile {}\"\n\n", protocol::kProtocolVersion, profile_name);
  out += "NS_ :\n\tNS_DESC_\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\n";
  out += "BS_:\n\n";
  out += "BU_: HOST";
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    if (protocol::node_in_mask(options.node_mask, node)) out += fmt::format(" VIMU{}", node);
  }
  out += "\n\n";

  DbcText dbc;
  const long sample_cycle_ms = std::max(1L, std::lround(1000.0 / info.output_rate_hz));
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    if (!protocol::node_in_mask(options.node_mask, node)) continue;
    for (std::uint8_t kind_index = 0; kind_index < protocol::kFrameKindCount; ++kind_index) {
      const auto kind = static_cast<FrameKind>(kind_index);
      const bool fd = kind == FrameKind::FdSample || kind == FrameKind::FdInfo;
      const std::uint16_t id = protocol::frame_id(options.bus_base, node, kind);
      const long cycle_ms = kind == FrameKind::Info || kind == FrameKind::FdInfo ? 1000L : sample_cycle_ms;
      if (fd) {
        add_message(dbc, id, node, kind, protocol::fd::frame_length(kind), protocol::fd::kSignals, info, cycle_ms, true);
      } else {
        add_message(dbc, id, node, kind, protocol::classic::kFrameLength, protocol::classic::kSignals, info, cycle_ms, false);
      }
    }
  }
  out += dbc.messages;
  out += fmt::format(
      "CM_ \"vimu CAN frames for profile {} ({}): gyro +-{} deg/s, accel +-{} g, {} Hz. "
      "Classic RATE, ACCEL, INFO: byte 0 CRC-8/SAE-J1850 over (id low, id high, bytes 1-7), byte 1 "
      "counter. Classic TIME: bytes 0-1 the sample check, CRC-16/M17 (poly 0x5935) over (TIME id low, id high, "
      "RATE bytes 1-7, ACCEL bytes 1-7, TIME bytes 2-7). CAN FD frames (FD_SAMPLE, FD_INFO; also the serial link's packets): bytes 0-3 "
      "CRC-32C over (id low, id high, bytes 4-end), bytes 4-7 counter. "
      "Generated by: vimu dbc --profile {}\";\n",
      profile_name, description, info.gyro_full_scale_dps, info.accel_full_scale_g, info.output_rate_hz, profile_name);
  out += dbc.comments;
  out += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n";
  // Vector's frame-format attribute, as CANdb++ writes it for CAN FD buses; canmatrix and
  // cantools read it (14 = StandardCAN_FD).
  out +=
      "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"reserved\",\"reserved\","
      "\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
      "\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n";
  out += "BA_DEF_ \"BusType\" STRING ;\n";
  out += "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n";
  out += "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n";
  out += "BA_DEF_DEF_ \"BusType\" \"CAN FD\";\n";
  out += "BA_ \"BusType\" \"CAN FD\";\n";
  out += dbc.attributes;
  out += dbc.values;
  return out;
}

}  // namespace vimu::host::io
