#include "vimu/protocol/classic.hpp"

#include "vimu/protocol/byte_order.hpp"
#include "vimu/protocol/crc.hpp"

namespace vimu::protocol::classic {
namespace {

constexpr std::int32_t kTemperatureMax = (1 << (kTemperatureBits - 1U)) - 1;
constexpr std::int32_t kTemperatureMin = -(1 << (kTemperatureBits - 1U));
constexpr std::uint16_t kTemperatureMask = (1U << kTemperatureBits) - 1U;

std::uint16_t temperature_to_wire(std::int16_t temperature_degc_q8) {
  std::int32_t value = (static_cast<std::int32_t>(temperature_degc_q8) + (1 << (kTemperatureShiftFromQ8 - 1U))) >> kTemperatureShiftFromQ8;
  if (value > kTemperatureMax) value = kTemperatureMax;
  if (value < kTemperatureMin) value = kTemperatureMin;
  return static_cast<std::uint16_t>(static_cast<std::uint32_t>(value) & kTemperatureMask);
}

void start_frame(CanFrame& frame, std::uint16_t bus_base, std::uint8_t node, FrameKind kind, std::uint8_t counter) {
  frame = CanFrame{};
  frame.id = frame_id(bus_base, node, kind);
  frame.format = FrameFormat::Classic;
  frame.length = kFrameLength;
  if (kind != FrameKind::Time) frame.data[kCounterByte] = counter;
}

void seal_frame(CanFrame& frame) { frame.data[kCrcByte] = frame_crc(frame.id, frame.data.data()); }

void encode_axes(CanFrame& frame, const std::array<std::int32_t, 3>& axes_q31) {
  for (std::size_t axis = 0; axis < 3; ++axis) {
    store_le16s(&frame.data[kAxisByte[axis]], q31_to_wire(axes_q31[axis]));
  }
}

bool layout_is_valid(const CanFrame& frame, FrameKind kind) {
  if (kind != FrameKind::Info) return true;  // every bit of RATE/ACCEL/TIME is a field
  switch (frame.data[kInfoPageByte]) {
    case 0:
      return frame.data[7] == 0;
    case 1:
      return true;
    case 2:
      return frame.data[7] == 0;
    default:
      return false;
  }
}

// Candidate true identities of a frame whose CRC fails: the same kind on the other nodes
// and the other CRC-8 kinds of the same node (what a gateway or software mix-up yields).
bool find_unique_misroute(const CanFrame& frame, std::uint16_t bus_base, const IdentifiedFrame& seen, std::uint16_t& intended_id) {
  unsigned matches = 0;
  const std::uint8_t carried = frame.data[kCrcByte];
  auto try_id = [&](std::uint16_t candidate) {
    if (candidate != frame.id && frame_crc(candidate, frame.data.data()) == carried) {
      ++matches;
      intended_id = candidate;
    }
  };
  for (std::uint8_t node = 0; node < kMaxNodes; ++node) try_id(frame_id(bus_base, node, seen.kind));
  for (std::uint8_t kind = 0; kind < kClassicKindCount; ++kind) {
    if (static_cast<FrameKind>(kind) != FrameKind::Time) try_id(frame_id(bus_base, seen.node, static_cast<FrameKind>(kind)));
  }
  return matches == 1;
}

}  // namespace

// Over the id's two bytes (low first) and data bytes 1..7: nine bytes, as two slices of four and one.
static_assert(kCrcByte == 0 && kFrameLength == 8);
std::uint8_t frame_crc(std::uint32_t id, const std::uint8_t* data) {
  std::uint8_t crc = Crc8SaeJ1850::update(Crc8SaeJ1850::kInit, static_cast<std::uint8_t>(id & 0xFFU),
                                          static_cast<std::uint8_t>((id >> 8U) & 0xFFU), data[1], data[2]);
  crc = Crc8SaeJ1850::update(crc, data[3], data[4], data[5], data[6]);
  return Crc8SaeJ1850::finish(Crc8SaeJ1850::update(crc, data[7]));
}

std::uint16_t sample_crc(const std::uint8_t* rate, const std::uint8_t* accel, const CanFrame& time) {
  std::uint16_t crc = Crc16M17::update(Crc16M17::kInit, static_cast<std::uint8_t>(time.id & 0xFFU));
  crc = Crc16M17::update(crc, static_cast<std::uint8_t>((time.id >> 8U) & 0xFFU));
  crc = Crc16M17::update(crc, rate + 1, kFrameLength - 1U);
  crc = Crc16M17::update(crc, accel + 1, kFrameLength - 1U);
  return Crc16M17::update(crc, time.data.data() + kTimeByte, kFrameLength - kTimeByte);
}

std::uint16_t read_sample_crc(const CanFrame& time) { return load_le16(&time.data[kSampleCrcByte]); }

void encode_sample(const SampleRecord& sample, std::uint16_t bus_base, std::uint8_t node, std::span<CanFrame, kFramesPerSample> out) {
  const auto counter = static_cast<std::uint8_t>(sample.counter);
  start_frame(out[0], bus_base, node, FrameKind::Rate, counter);
  encode_axes(out[0], sample.gyro_fs_q31);
  start_frame(out[1], bus_base, node, FrameKind::Accel, counter);
  encode_axes(out[1], sample.accel_fs_q31);
  start_frame(out[2], bus_base, node, FrameKind::Time, counter);
  store_le32(&out[2].data[kTimeByte], static_cast<std::uint32_t>(sample.sensor_time_ns / 1000U));
  const auto status_bits = static_cast<std::uint16_t>((sample.status & kStatusAllFlags) << kTemperatureBits);
  store_le16(&out[2].data[kTemperatureStatusByte],
             static_cast<std::uint16_t>(temperature_to_wire(sample.temperature_degc_q8) | status_bits));
  seal_frame(out[0]);
  seal_frame(out[1]);
  store_le16(&out[2].data[kSampleCrcByte], sample_crc(out[0].data.data(), out[1].data.data(), out[2]));
}

void encode_info_page(const DeviceInfo& info, std::uint8_t page, std::uint8_t info_counter, std::uint16_t bus_base, std::uint8_t node,
                      CanFrame& out) {
  start_frame(out, bus_base, node, FrameKind::Info, info_counter);
  out.data[kInfoPageByte] = page;
  switch (page) {
    case 0:
      out.data[3] = info.protocol_version;
      out.data[4] = info.profile_id;
      store_le16(&out.data[5], info.output_rate_hz);
      break;
    case 1:
      store_le16(&out.data[3], info.gyro_full_scale_dps);
      out.data[5] = info.accel_full_scale_g;
      out.data[6] = info.firmware_major;
      out.data[7] = info.firmware_minor;
      break;
    default:
      out.data[kInfoPageByte] = 2;
      store_le32(&out.data[3], info.config_hash);
      break;
  }
  seal_frame(out);
}

FrameCheck check_frame(const CanFrame& frame, std::uint16_t bus_base) {
  FrameCheck check;
  if (frame.extended) return check;  // Foreign
  const IdentifiedFrame seen = identify_id(bus_base, frame.id);
  if (!seen.valid || static_cast<std::uint8_t>(seen.kind) >= kClassicKindCount) return check;
  check.node = seen.node;
  check.kind = seen.kind;
  if (frame.format != FrameFormat::Classic || frame.length != kFrameLength) {
    check.verdict = FrameVerdict::BadLength;
    return check;
  }
  if (seen.kind == FrameKind::Time) {
    check.verdict = FrameVerdict::Accepted;  // judged with its sample's RATE and ACCEL
    return check;
  }
  check.counter = frame.data[kCounterByte];
  if (frame_crc(frame.id, frame.data.data()) != frame.data[kCrcByte]) {
    check.verdict = find_unique_misroute(frame, bus_base, seen, check.intended_id) ? FrameVerdict::Misrouted : FrameVerdict::Corrupted;
    return check;
  }
  check.verdict = layout_is_valid(frame, seen.kind) ? FrameVerdict::Accepted : FrameVerdict::BadLayout;
  return check;
}

std::array<std::int16_t, 3> read_axes(const CanFrame& frame) {
  return {load_le16s(&frame.data[kAxisByte[0]]), load_le16s(&frame.data[kAxisByte[1]]), load_le16s(&frame.data[kAxisByte[2]])};
}

std::uint32_t read_time_us(const CanFrame& frame) { return load_le32(&frame.data[kTimeByte]); }

std::int16_t read_temperature_q4(const CanFrame& frame) {
  const std::uint16_t raw = load_le16(&frame.data[kTemperatureStatusByte]) & kTemperatureMask;
  // Sign-extend int12: shift the sign bit to bit 15, then arithmetic-shift back.
  const auto widened = static_cast<std::int16_t>(static_cast<std::uint16_t>(raw << (16U - kTemperatureBits)));
  return static_cast<std::int16_t>(widened >> (16U - kTemperatureBits));
}

std::uint8_t read_status(const CanFrame& frame) {
  return static_cast<std::uint8_t>(load_le16(&frame.data[kTemperatureStatusByte]) >> kTemperatureBits);
}

std::uint8_t read_info_page(const CanFrame& frame) { return frame.data[kInfoPageByte]; }

std::uint8_t merge_info_page(const CanFrame& frame, DeviceInfo& info) {
  const std::uint8_t page = read_info_page(frame);
  switch (page) {
    case 0:
      info.protocol_version = frame.data[3];
      info.profile_id = frame.data[4];
      info.output_rate_hz = load_le16(&frame.data[5]);
      break;
    case 1:
      info.gyro_full_scale_dps = load_le16(&frame.data[3]);
      info.accel_full_scale_g = frame.data[5];
      info.firmware_major = frame.data[6];
      info.firmware_minor = frame.data[7];
      break;
    case 2:
      info.config_hash = load_le32(&frame.data[3]);
      break;
    default:
      return 0;
  }
  return static_cast<std::uint8_t>(1U << page);
}

}  // namespace vimu::protocol::classic
