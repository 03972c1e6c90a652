#include "vimu/protocol/fd.hpp"

#include "vimu/protocol/byte_order.hpp"
#include "vimu/protocol/crc.hpp"

namespace vimu::protocol::fd {
namespace {

std::uint8_t expected_length(FrameKind kind) { return kind == FrameKind::FdSample ? kSampleLength : kInfoLength; }

void start_frame(CanFrame& frame, std::uint16_t bus_base, std::uint8_t node, FrameKind kind, std::uint32_t counter) {
  frame = CanFrame{};
  frame.id = frame_id(bus_base, node, kind);
  frame.format = FrameFormat::Fd;
  frame.fd_flags = kFdFlagBitRateSwitch;
  frame.length = expected_length(kind);
  store_le32(&frame.data[kCounterByte], counter);
}

void seal_frame(CanFrame& frame) { store_le32(&frame.data[kCrcByte], frame_crc(frame.id, frame.data.data(), frame.length)); }

bool reserved_are_zero(const CanFrame& frame, std::uint8_t first) {
  for (std::size_t i = first; i < frame.length; ++i) {
    if (frame.data[i] != 0) return false;
  }
  return true;
}

bool find_unique_misroute(const CanFrame& frame, std::uint16_t bus_base, const IdentifiedFrame& seen, std::uint16_t& intended_id) {
  unsigned matches = 0;
  const std::uint32_t carried = load_le32(&frame.data[kCrcByte]);
  for (std::uint8_t node = 0; node < kMaxNodes; ++node) {
    const std::uint16_t candidate = frame_id(bus_base, node, seen.kind);
    if (candidate != frame.id && frame_crc(candidate, frame.data.data(), frame.length) == carried) {
      ++matches;
      intended_id = candidate;
    }
  }
  return matches == 1;
}

}  // namespace

std::uint32_t frame_crc(std::uint32_t id, const std::uint8_t* data, std::uint8_t length) {
  std::uint32_t crc = Crc32c::kInit;
  crc = Crc32c::update(crc, static_cast<std::uint8_t>(id & 0xFFU));
  crc = Crc32c::update(crc, static_cast<std::uint8_t>((id >> 8U) & 0xFFU));
  crc = Crc32c::update(crc, data + kCounterByte, static_cast<std::size_t>(length - kCounterByte));
  return Crc32c::finish(crc);
}

void encode_sample(const SampleRecord& sample, std::uint16_t bus_base, std::uint8_t node, CanFrame& out) {
  start_frame(out, bus_base, node, FrameKind::FdSample, sample.counter);
  store_le64(&out.data[kTimeByte], sample.sensor_time_ns);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    store_le32s(&out.data[kGyroByte + 4 * axis], sample.gyro_fs_q31[axis]);
    store_le32s(&out.data[kAccelByte + 4 * axis], sample.accel_fs_q31[axis]);
  }
  store_le16s(&out.data[kTemperatureByte], sample.temperature_degc_q8);
  out.data[kStatusByte] = static_cast<std::uint8_t>(sample.status & kStatusAllFlags);
  seal_frame(out);
}

void encode_info(const DeviceInfo& info, std::uint32_t info_counter, std::uint16_t bus_base, std::uint8_t node, CanFrame& out) {
  start_frame(out, bus_base, node, FrameKind::FdInfo, info_counter);
  store_le32(&out.data[kInfoConfigHashByte], info.config_hash);
  store_le16(&out.data[kInfoRateByte], info.output_rate_hz);
  store_le16(&out.data[kInfoGyroRangeByte], info.gyro_full_scale_dps);
  out.data[kInfoProtocolByte] = info.protocol_version;
  out.data[kInfoProfileByte] = info.profile_id;
  out.data[kInfoAccelRangeByte] = info.accel_full_scale_g;
  out.data[kInfoFirmwareMajorByte] = info.firmware_major;
  out.data[kInfoFirmwareMinorByte] = info.firmware_minor;
  seal_frame(out);
}

FrameCheck check_frame(const CanFrame& frame, std::uint16_t bus_base) {
  FrameCheck check;
  if (frame.extended) return check;
  const IdentifiedFrame seen = identify_id(bus_base, frame.id);
  if (!seen.valid || (seen.kind != FrameKind::FdSample && seen.kind != FrameKind::FdInfo)) return check;
  check.node = seen.node;
  check.kind = seen.kind;
  if (frame.format != FrameFormat::Fd || frame.length != expected_length(seen.kind)) {
    check.verdict = FrameVerdict::BadLength;
    return check;
  }
  check.counter = load_le32(&frame.data[kCounterByte]);
  if (frame_crc(frame.id, frame.data.data(), frame.length) != load_le32(&frame.data[kCrcByte])) {
    check.verdict = find_unique_misroute(frame, bus_base, seen, check.intended_id) ? FrameVerdict::Misrouted : FrameVerdict::Corrupted;
    return check;
  }
  const bool reserved_ok = seen.kind == FrameKind::FdSample
                               ? reserved_are_zero(frame, kSampleReservedByte) && (frame.data[kStatusByte] & ~kStatusAllFlags) == 0
                               : reserved_are_zero(frame, kInfoReservedByte);
  check.verdict = reserved_ok ? FrameVerdict::Accepted : FrameVerdict::BadLayout;
  return check;
}

SampleRecord read_sample(const CanFrame& frame) {
  SampleRecord sample;
  sample.counter = load_le32(&frame.data[kCounterByte]);
  sample.sensor_time_ns = load_le64(&frame.data[kTimeByte]);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    sample.gyro_fs_q31[axis] = load_le32s(&frame.data[kGyroByte + 4 * axis]);
    sample.accel_fs_q31[axis] = load_le32s(&frame.data[kAccelByte + 4 * axis]);
  }
  sample.temperature_degc_q8 = load_le16s(&frame.data[kTemperatureByte]);
  sample.status = frame.data[kStatusByte];
  return sample;
}

DeviceInfo read_info(const CanFrame& frame) {
  DeviceInfo info;
  info.config_hash = load_le32(&frame.data[kInfoConfigHashByte]);
  info.output_rate_hz = load_le16(&frame.data[kInfoRateByte]);
  info.gyro_full_scale_dps = load_le16(&frame.data[kInfoGyroRangeByte]);
  info.protocol_version = frame.data[kInfoProtocolByte];
  info.profile_id = frame.data[kInfoProfileByte];
  info.accel_full_scale_g = frame.data[kInfoAccelRangeByte];
  info.firmware_major = frame.data[kInfoFirmwareMajorByte];
  info.firmware_minor = frame.data[kInfoFirmwareMinorByte];
  return info;
}

FrameVerdict Assembler::push(const CanFrame& frame) {
  const FrameCheck check = check_frame(frame, bus_base_);
  if (check.verdict == FrameVerdict::Foreign || check.node != node_) return FrameVerdict::Foreign;
  if (check.verdict != FrameVerdict::Accepted) return check.verdict;
  const std::uint32_t crc = load_le32(&frame.data[kCrcByte]);
  const bool is_sample = check.kind == FrameKind::FdSample;
  LastFrame& last = is_sample ? last_sample_ : last_info_;
  if (last.seen && last.counter == check.counter) {
    if (crc == last.crc) return FrameVerdict::Duplicate;
    // A changed INFO under a repeated counter is judged by the stream guard (a sender that
    // restarts within its first second repeats INFO counters with a new configuration).
    if (is_sample) return FrameVerdict::Stale;
  }
  last = {true, check.counter, crc};
  event_ = StreamEvent{};
  event_.kind = is_sample ? StreamEventKind::Sample : StreamEventKind::Info;
  event_.format = FrameFormat::Fd;
  event_.frames = 1;
  event_.present = kind_bit(check.kind);
  event_.counter = check.counter;
  if (is_sample) {
    event_.sample = read_sample(frame);
    event_.has_time = true;
    event_.time_ns = event_.sample.sensor_time_ns;
  } else {
    event_.frame = frame;
  }
  has_event_ = true;
  return FrameVerdict::Accepted;
}

bool Assembler::pop(StreamEvent& out) {
  if (!has_event_) return false;
  out = event_;
  has_event_ = false;
  return true;
}

}  // namespace vimu::protocol::fd
