#include "vimu/protocol/classic_assembler.hpp"

#include <algorithm>
#include <bit>

#include "vimu/protocol/byte_order.hpp"

namespace vimu::protocol::classic {

Assembler::Assembler(std::uint8_t node, std::uint16_t bus_base) : node_(node), bus_base_(bus_base) {}

FrameVerdict Assembler::repeat_verdict(const CanFrame& frame, FrameKind kind, std::uint8_t counter) const {
  const LastFrame& last = last_[static_cast<std::uint8_t>(kind)];
  if (!last.seen || last.counter != counter) return FrameVerdict::Accepted;
  for (std::size_t i = 0; i < kFrameLength; ++i) {
    if (last.bytes[i] != frame.data[i]) return FrameVerdict::Stale;
  }
  return FrameVerdict::Duplicate;
}

Assembler::Group* Assembler::find_open(std::uint8_t counter) {
  for (auto& group : groups_) {
    if (group.open && group.counter == counter) return &group;
  }
  return nullptr;
}

Assembler::Group& Assembler::open_group(std::uint8_t counter) {
  Group* slot = nullptr;
  Group* oldest = nullptr;
  for (auto& group : groups_) {
    if (!group.open) {
      if (slot == nullptr) slot = &group;
    } else if (oldest == nullptr || group.opened < oldest->opened) {
      oldest = &group;
    }
  }
  if (slot == nullptr) {
    emit_fragment(*oldest);
    slot = oldest;
  }
  *slot = Group{};
  slot->open = true;
  slot->counter = counter;
  slot->opened = frames_in_;
  return *slot;
}

// Keeps a frame's bytes (and its counter) as the last of its kind.
void Assembler::remember(LastFrame& slot, std::uint8_t counter, const CanFrame& frame) {
  slot = {true, counter, {}};
  std::copy_n(frame.data.begin(), kFrameLength, slot.bytes.begin());
}

void Assembler::fill(Group& group, const CanFrame& frame, FrameKind kind) {
  switch (kind) {
    case FrameKind::Rate:
      std::copy_n(frame.data.begin(), kFrameLength, group.rate_bytes.begin());
      break;
    case FrameKind::Accel:
      std::copy_n(frame.data.begin(), kFrameLength, group.accel_bytes.begin());
      break;
    default:
      group.time_us = read_time_us(frame);
      group.temperature_q4 = read_temperature_q4(frame);
      group.status = read_status(frame);
      break;
  }
  group.present = static_cast<std::uint8_t>(group.present | kind_bit(kind));
  group.idle = 0;
}

void Assembler::age_groups(const Group* joined) {
  // Oldest first, so that fragments leave in the order their first frames arrived.
  for (;;) {
    Group* oldest = nullptr;
    for (auto& group : groups_) {
      if (group.open && &group != joined && group.idle + 1U >= kCloseAfterFrames && (oldest == nullptr || group.opened < oldest->opened)) {
        oldest = &group;
      }
    }
    if (oldest == nullptr) break;
    emit_fragment(*oldest);
  }
  for (auto& group : groups_) {
    if (group.open && &group != joined) ++group.idle;
  }
}

void Assembler::close_opened_before(std::uint64_t opened) {
  for (;;) {
    Group* oldest = nullptr;
    for (auto& group : groups_) {
      if (group.open && group.opened < opened && (oldest == nullptr || group.opened < oldest->opened)) oldest = &group;
    }
    if (oldest == nullptr) return;
    emit_fragment(*oldest);
  }
}

void Assembler::emit(const StreamEvent& event) {
  if (!events_.push_overwriting(event)) ++event_overflow_;
}

void Assembler::emit_fragment(Group& group) {
  StreamEvent event;
  event.kind = StreamEventKind::Fragment;
  event.format = FrameFormat::Classic;
  event.present = group.present;
  event.frames = static_cast<std::uint8_t>(std::popcount(static_cast<unsigned>(group.present & kCompleteMask)));
  event.counter = group.counter;
  event.has_time = false;  // a group is complete the moment its TIME is bound
  group.open = false;
  emit(event);
}

void Assembler::emit_sample(Group& group) {
  StreamEvent event;
  event.kind = StreamEventKind::Sample;
  event.format = FrameFormat::Classic;
  event.present = kCompleteMask;
  event.frames = kFramesPerSample;
  event.counter = group.counter;
  event.has_time = true;
  event.time_ns = static_cast<std::uint64_t>(group.time_us) * 1000U;
  SampleRecord& sample = event.sample;
  sample.counter = group.counter;
  sample.sensor_time_ns = event.time_ns;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    sample.gyro_fs_q31[axis] = wire_to_q31(load_le16s(&group.rate_bytes[kAxisByte[axis]]));
    sample.accel_fs_q31[axis] = wire_to_q31(load_le16s(&group.accel_bytes[kAxisByte[axis]]));
  }
  sample.temperature_degc_q8 = static_cast<std::int16_t>(static_cast<std::uint16_t>(group.temperature_q4) << kTemperatureShiftFromQ8);
  sample.status = group.status;
  group.open = false;
  emit(event);
}

// The oldest open group with RATE and ACCEL whose sample check the TIME frame carries.
// `own_pair_waiting`: the newest open group is such a pair, so TIME (its sample's last frame)
// had its own RATE and ACCEL to be checked against; an older pair is an earlier sample's.
Assembler::Group* Assembler::bind_time(const CanFrame& frame, bool& own_pair_waiting) {
  const std::uint16_t carried = read_sample_crc(frame);
  Group* bound = nullptr;
  const Group* newest = nullptr;
  for (auto& group : groups_) {
    if (!group.open) continue;
    if (newest == nullptr || group.opened > newest->opened) newest = &group;
    if (group.present == kPairMask && (bound == nullptr || group.opened < bound->opened) &&
        sample_crc(group.rate_bytes.data(), group.accel_bytes.data(), frame) == carried) {
      bound = &group;
    }
  }
  own_pair_waiting = newest != nullptr && newest->present == kPairMask;
  return bound;
}

FrameVerdict Assembler::push_time(const CanFrame& frame) {
  LastFrame& last = last_[static_cast<std::uint8_t>(FrameKind::Time)];
  if (last.seen && std::equal(last.bytes.begin(), last.bytes.end(), frame.data.begin())) return FrameVerdict::Duplicate;
  bool own_pair_waiting = false;
  Group* group = bind_time(frame, own_pair_waiting);
  if (group == nullptr) {
    LastFrame& rate = stale_[0];
    LastFrame& accel = stale_[1];
    if (rate.seen && accel.seen && sample_crc(rate.bytes.data(), accel.bytes.data(), frame) == read_sample_crc(frame)) {
      rate.seen = accel.seen = false;
      return FrameVerdict::Stale;
    }
    if (own_pair_waiting) return FrameVerdict::Corrupted;
    remember(last, 0, frame);
    hold_time(frame);
    return FrameVerdict::Accepted;
  }
  ++frames_in_;
  remember(last, 0, frame);
  fill(*group, frame, FrameKind::Time);
  age_groups(group);
  age_held();
  close_opened_before(group->opened);
  emit_sample(*group);
  return FrameVerdict::Accepted;
}

Assembler::HeldTime* Assembler::oldest_held() {
  HeldTime* oldest = nullptr;
  for (auto& held : held_) {
    if (held.held && (oldest == nullptr || held.arrived < oldest->arrived)) oldest = &held;
  }
  return oldest;
}

void Assembler::hold_time(const CanFrame& frame) {
  HeldTime* slot = std::find_if(held_.begin(), held_.end(), [](const HeldTime& held) { return !held.held; });
  if (slot == held_.end()) {  // every slot waits: the oldest gives up
    slot = oldest_held();
    release(*slot);
  }
  age_held();
  *slot = {true, 0, frames_in_++, frame};
}

// A group that just became a RATE + ACCEL pair, checked against the held TIME frames (oldest
// first): the one whose sample check it passes completes the sample.
void Assembler::complete_with_held(Group& group) {
  HeldTime* match = nullptr;
  for (auto& held : held_) {
    if (held.held && (match == nullptr || held.arrived < match->arrived) &&
        sample_crc(group.rate_bytes.data(), group.accel_bytes.data(), held.frame) == read_sample_crc(held.frame)) {
      match = &held;
    }
  }
  if (match == nullptr) return;
  match->held = false;
  fill(group, match->frame, FrameKind::Time);
  close_opened_before(group.opened);
  emit_sample(group);
}

void Assembler::age_held() {
  for (auto& held : held_) {
    if (held.held && ++held.idle >= kCloseAfterFrames) release(held);
  }
}

void Assembler::release(HeldTime& held) {
  held.held = false;
  StreamEvent event;
  event.kind = StreamEventKind::Rejected;
  event.format = FrameFormat::Classic;
  event.frames = 0;  // as a frame rejected on arrival: none taken into the stream
  event.present = kind_bit(FrameKind::Time);
  event.verdict = FrameVerdict::Unverified;
  emit(event);
}

FrameVerdict Assembler::push(const CanFrame& frame) {
  const FrameCheck check = check_frame(frame, bus_base_);
  if (check.verdict == FrameVerdict::Foreign || check.node != node_) return FrameVerdict::Foreign;
  if (check.verdict != FrameVerdict::Accepted) return check.verdict;
  if (check.kind == FrameKind::Time) return push_time(frame);
  const FrameVerdict repeat = repeat_verdict(frame, check.kind, check.counter);
  if (repeat == FrameVerdict::Duplicate) return repeat;
  LastFrame& last = last_[static_cast<std::uint8_t>(check.kind)];
  if (check.kind == FrameKind::Info) {
    // A changed INFO under a repeated counter is judged by the stream guard (a sender that
    // restarts within its first second repeats INFO counters with a new configuration).
    remember(last, check.counter, frame);
    StreamEvent event;
    event.kind = StreamEventKind::Info;
    event.format = FrameFormat::Classic;
    event.frames = 1;
    event.present = kind_bit(FrameKind::Info);
    event.counter = check.counter;
    event.frame = frame;
    emit(event);
    return FrameVerdict::Accepted;
  }
  Group* group = find_open(check.counter);
  if (repeat == FrameVerdict::Stale) {
    // Same counter, other bytes: in an open group whose slot is taken, two frames claim one
    // place and the stream guard must judge them apart; after the group closed, the sender's
    // counter is frozen.
    if (group == nullptr || (group->present & kind_bit(check.kind)) == 0) {
      remember(stale_[check.kind == FrameKind::Rate ? 0 : 1], check.counter, frame);
      return FrameVerdict::Stale;
    }
    emit_fragment(*group);
    group = nullptr;
  } else if (group != nullptr && (group->present & kind_bit(check.kind)) != 0) {
    emit_fragment(*group);  // its slot holds an older frame of this kind with this counter
    group = nullptr;
  }
  ++frames_in_;
  remember(last, check.counter, frame);
  if (group == nullptr) group = &open_group(check.counter);
  fill(*group, frame, check.kind);
  age_groups(group);
  if (group->present == kPairMask) complete_with_held(*group);
  age_held();
  return FrameVerdict::Accepted;
}

void Assembler::finish() {
  for (HeldTime* held = oldest_held(); held != nullptr; held = oldest_held()) release(*held);
  close_opened_before(UINT64_MAX);
}

}  // namespace vimu::protocol::classic
