#include "vimu/protocol/classic_reassembler.hpp"

namespace vimu::protocol::classic {

Reassembler::Reassembler(std::uint8_t node, std::uint16_t bus_base) : node_(node), bus_base_(bus_base) {}

FrameVerdict Reassembler::check_stream(Stream& stream, const CanFrame& frame, std::uint8_t counter) const {
  if (!stream.seen) return FrameVerdict::Accepted;
  std::uint8_t distance = 0;
  switch (classify_counter_step<std::uint8_t>(stream.last_counter, counter, distance)) {
    case CounterStep::Next: return FrameVerdict::Accepted;
    case CounterStep::Repeat: {
      for (std::size_t i = 0; i < kFrameLength; ++i) {
        if (stream.last_bytes[i] != frame.data[i]) return FrameVerdict::Stale;
      }
      return FrameVerdict::Duplicate;
    }
    case CounterStep::Backward: return FrameVerdict::Reordered;
  }
  return FrameVerdict::Reordered;
}

FrameVerdict Reassembler::push(const CanFrame& frame) {
  const FrameCheck check = check_frame(frame, bus_base_);
  FrameVerdict verdict = check.verdict;
  if (verdict != FrameVerdict::Foreign && check.node != node_) verdict = FrameVerdict::Foreign;
  if (verdict != FrameVerdict::Accepted) {
    counters_.count(verdict);
    return verdict;
  }
  Stream& stream = streams_[static_cast<std::uint8_t>(check.kind)];
  verdict = check_stream(stream, frame, check.counter);
  const bool is_data = check.kind != FrameKind::Info;
  if (is_data && verdict == FrameVerdict::Accepted && reference_valid_) {
    const std::uint8_t distance = distance_from_reference(check.counter);
    if (distance == 0 || distance >= 128) verdict = FrameVerdict::Reordered;  // its group is closed
  }
  if (is_data && verdict == FrameVerdict::Reordered) {
    if (++consecutive_backward_ < kResyncAfterBackwardFrames) {
      counters_.count(verdict);
      return verdict;
    }
    // Sustained "past" counters: the sender jumped ahead. Drop the open groups and restart.
    for (auto& group : groups_) group.open = false;
    const bool info_seen = streams_[static_cast<std::uint8_t>(FrameKind::Info)].seen;
    for (auto& any_stream : streams_) any_stream.seen = false;
    streams_[static_cast<std::uint8_t>(FrameKind::Info)].seen = info_seen;
    reference_valid_ = false;
    resync_pending_ = true;
    ++counters_.resyncs;
    verdict = FrameVerdict::Accepted;
  }
  if (verdict != FrameVerdict::Accepted) {
    counters_.count(verdict);
    return verdict;
  }
  if (is_data) consecutive_backward_ = 0;
  counters_.count(FrameVerdict::Accepted);
  stream.seen = true;
  stream.last_counter = check.counter;
  for (std::size_t i = 0; i < kFrameLength; ++i) stream.last_bytes[i] = frame.data[i];

  if (!is_data) {
    info_pages_ |= merge_info_page(frame, info_);
    return verdict;
  }
  if (!reference_valid_) {
    reference_ = static_cast<std::uint8_t>(check.counter - 1U);
    reference_valid_ = true;
  }
  Group& group = group_for(check.counter);
  switch (check.kind) {
    case FrameKind::Rate: group.gyro = read_axes(frame); break;
    case FrameKind::Accel: group.accel = read_axes(frame); break;
    default:
      group.time_us = read_time_us(frame);
      group.temperature_q4 = read_temperature_q4(frame);
      group.status = read_status(frame);
      break;
  }
  group.present = static_cast<std::uint8_t>(group.present | (1U << static_cast<std::uint8_t>(check.kind)));
  if (group.present == kCompleteMask) {
    close_groups_before(group.counter);
    close(group);
  }
  return verdict;
}

Reassembler::Group& Reassembler::group_for(std::uint8_t counter) {
  Group* free_slot = nullptr;
  Group* oldest = nullptr;
  for (auto& group : groups_) {
    if (group.open && group.counter == counter) return group;
    if (!group.open && free_slot == nullptr) free_slot = &group;
    if (group.open && (oldest == nullptr ||
                       distance_from_reference(group.counter) < distance_from_reference(oldest->counter))) {
      oldest = &group;
    }
  }
  if (free_slot == nullptr) {
    close(*oldest);
    free_slot = oldest;
  }
  *free_slot = Group{};
  free_slot->open = true;
  free_slot->counter = counter;
  return *free_slot;
}

void Reassembler::close_groups_before(std::uint8_t counter) {
  for (;;) {
    Group* oldest = nullptr;
    for (auto& group : groups_) {
      if (group.open && distance_from_reference(group.counter) < distance_from_reference(counter) &&
          (oldest == nullptr || distance_from_reference(group.counter) < distance_from_reference(oldest->counter))) {
        oldest = &group;
      }
    }
    if (oldest == nullptr) return;
    close(*oldest);
  }
}

std::uint64_t Reassembler::steps_since_reference(const Group& group) const {
  const std::uint64_t counter_steps = distance_from_reference(group.counter);
  const bool has_time = (group.present & (1U << static_cast<std::uint8_t>(FrameKind::Time))) != 0;
  if (!has_time || !reference_time_valid_ || rate_hz() == 0) return resync_pending_ ? 0 : counter_steps;
  const std::uint64_t elapsed_us = static_cast<std::uint32_t>(group.time_us - reference_time_us_);
  const std::uint64_t time_steps = (elapsed_us * rate_hz() + 500000U) / 1000000U;
  if (resync_pending_) return time_steps;
  if (time_steps <= counter_steps) return counter_steps;
  // The counter wrapped: take the count congruent to the counter that is nearest the time.
  return counter_steps + 256U * ((time_steps - counter_steps + 128U) / 256U);
}

void Reassembler::close(Group& group) {
  const std::uint64_t steps = steps_since_reference(group);
  if (steps > 1) counters_.samples_lost += steps - 1;
  resync_pending_ = false;
  const bool complete = group.present == kCompleteMask;
  if (complete) {
    SampleRecord sample;
    sample.counter = group.counter;
    sample.sensor_time_ns = static_cast<std::uint64_t>(group.time_us) * 1000U;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      sample.gyro_fs_q31[axis] = wire_to_q31(group.gyro[axis]);
      sample.accel_fs_q31[axis] = wire_to_q31(group.accel[axis]);
    }
    sample.temperature_degc_q8 =
        static_cast<std::int16_t>(static_cast<std::uint16_t>(group.temperature_q4) << kTemperatureShiftFromQ8);
    sample.status = group.status;
    if (!output_.push_overwriting(sample)) ++counters_.output_overflow;
    ++counters_.samples_complete;
    any_emitted_ = true;
  } else if (any_emitted_) {
    ++counters_.samples_incomplete;
  } else {
    ++counters_.startup_partial;
  }
  const bool has_time = (group.present & (1U << static_cast<std::uint8_t>(FrameKind::Time))) != 0;
  reference_ = group.counter;
  reference_time_valid_ = has_time;
  reference_time_us_ = group.time_us;
  group.open = false;
}

void Reassembler::finish() {
  if (!reference_valid_) return;
  close_groups_before(static_cast<std::uint8_t>(reference_ + 128U));
}

}  // namespace vimu::protocol::classic
