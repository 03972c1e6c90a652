#include "vimu/boards/linux/fault_injector.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <string>
#include <stdexcept>

#include "vimu/protocol/frame_formats.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::boards::linux_board {
namespace {

constexpr const char* kAxisNames[6] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};

template <typename T>
T parse_number(std::string_view text, std::string_view key, std::string_view fault) {
  T value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error == std::errc::result_out_of_range) {
    throw std::invalid_argument("fault '" + std::string(fault) + "': " + std::string(key) + "=" + std::string(text) +
                                " is too large (at most " + std::to_string(std::numeric_limits<T>::max()) + ")");
  }
  if (error != std::errc() || end != text.data() + text.size()) {
    throw std::invalid_argument("fault '" + std::string(fault) + "': " + std::string(key) + "=" + std::string(text) + " is not a number");
  }
  return value;
}

std::int32_t saturating_add(std::int32_t value, std::int64_t delta) {
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(std::int64_t{value} + delta, INT32_MIN, INT32_MAX));
}

}  // namespace

const char* fault_kind_name(FaultKind kind) {
  static constexpr const char* kNames[kFaultKinds] = {"drop", "corrupt", "duplicate", "reorder", "delay", "stuck", "outlier", "frozen"};
  return kNames[static_cast<std::size_t>(kind)];
}

FaultSpec parse_fault(std::string_view text) {
  FaultSpec spec;
  const std::size_t colon = text.find(':');
  const std::string_view kind = text.substr(0, colon);
  bool known = false;
  for (std::size_t k = 0; k < kFaultKinds; ++k) {
    if (kind == fault_kind_name(static_cast<FaultKind>(k))) {
      spec.kind = static_cast<FaultKind>(k);
      known = true;
    }
  }
  if (!known) {
    throw std::invalid_argument("unknown fault '" + std::string(kind) +
                                "' (drop, corrupt, duplicate, reorder, delay, stuck, outlier, frozen)");
  }
  std::string_view rest = colon == std::string_view::npos ? std::string_view() : text.substr(colon + 1);
  bool has_trigger = false;
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    const std::size_t equals = item.find('=');
    if (equals == std::string_view::npos)
      throw std::invalid_argument("fault '" + std::string(text) + "': '" + std::string(item) + "' is not key=value");
    const std::string_view key = item.substr(0, equals), value = item.substr(equals + 1);
    if (key == "rate") {
      spec.rate = parse_number<double>(value, key, text);
      if (!(spec.rate >= 0 && spec.rate <= 1)) throw std::invalid_argument("fault '" + std::string(text) + "': rate must be in [0, 1]");
      has_trigger = true;
    } else if (key == "every") {
      spec.every = parse_number<std::uint64_t>(value, key, text);
      if (spec.every == 0) throw std::invalid_argument("fault '" + std::string(text) + "': every must be at least 1");
      has_trigger = true;
    } else if (key == "at") {
      std::string_view list = value;
      while (!list.empty()) {
        const std::size_t semicolon = list.find(';');
        spec.at.push_back(parse_number<std::uint64_t>(list.substr(0, semicolon), key, text));
        list = semicolon == std::string_view::npos ? std::string_view() : list.substr(semicolon + 1);
      }
      std::sort(spec.at.begin(), spec.at.end());
      has_trigger = true;
    } else if (key == "length") {
      spec.length = parse_number<std::uint64_t>(value, key, text);
      if (spec.length == 0) throw std::invalid_argument("fault '" + std::string(text) + "': length must be at least 1");
    } else if (key == "axis") {
      const auto found = std::find(std::begin(kAxisNames), std::end(kAxisNames), value);
      if (found == std::end(kAxisNames))
        throw std::invalid_argument("fault '" + std::string(text) + "': unknown axis '" + std::string(value) + "'");
      spec.axis = static_cast<std::size_t>(found - std::begin(kAxisNames));
    } else if (key == "size") {
      spec.size_fs = parse_number<double>(value, key, text);
      if (!(spec.size_fs > -2 && spec.size_fs < 2 && spec.size_fs != 0))
        throw std::invalid_argument("fault '" + std::string(text) + "': size must be a non-zero fraction of full scale in (-2, 2)");
    } else if (key == "ms") {
      const double ms = parse_number<double>(value, key, text);
      if (!(ms > 0 && ms <= 10000)) throw std::invalid_argument("fault '" + std::string(text) + "': ms must be in (0, 10000]");
      spec.delay_ns = static_cast<std::int64_t>(ms * 1e6);
    } else if (key == "bits") {
      spec.bits = parse_number<unsigned>(value, key, text);
      if (spec.bits == 0 || spec.bits > 8) throw std::invalid_argument("fault '" + std::string(text) + "': bits must be 1..8");
    } else if (key == "frames") {
      spec.frames = parse_number<unsigned>(value, key, text);
      if (spec.frames == 0 || spec.frames > protocol::classic::kFramesPerSample) {
        throw std::invalid_argument("fault '" + std::string(text) + "': frames must be 1.." +
                                    std::to_string(protocol::classic::kFramesPerSample) + " (a classic sample's frames)");
      }
    } else {
      throw std::invalid_argument("fault '" + std::string(text) + "': unknown key '" + std::string(key) + "'");
    }
  }
  if (!has_trigger) throw std::invalid_argument("fault '" + std::string(text) + "': give rate=, every= or at=");
  return spec;
}

FaultInjector::FaultInjector(std::vector<FaultSpec> faults, std::uint64_t seed, firmware::Encoding encoding, std::uint16_t bus_base,
                             std::uint8_t node, bool paced)
    : faults_(std::move(faults)),
      random_(seed ^ 0x6661756c74ULL),  // own stream: faults never change the sensor's noise
      encoding_(encoding),
      bus_base_(bus_base),
      node_(node),
      active_until_(faults_.size(), 0),
      held_value_(faults_.size(), 0),
      paced_(paced) {}

bool FaultInjector::triggers(std::size_t index, std::uint64_t k) {
  const FaultSpec& f = faults_[index];
  bool fire = std::binary_search(f.at.begin(), f.at.end(), k);
  if (f.every > 0 && k > 0 && k % f.every == 0) fire = true;
  // The draw happens every sample for rate faults so the sequence does not depend on others.
  if (f.rate > 0 && std::uniform_real_distribution<double>(0, 1)(random_) < f.rate) fire = true;
  return fire;
}

void FaultInjector::encode_sample(firmware::StepOutput& out) const {
  // Sample frames follow any INFO frames; re-encode them from the (changed) record.
  if (encoding_ == firmware::Encoding::Classic) {
    protocol::classic::SampleFrames frames{};
    protocol::classic::encode_sample(out.sample, bus_base_, node_, frames);
    std::copy(frames.begin(), frames.end(), out.frames.begin() + static_cast<std::ptrdiff_t>(out.frame_count - frames.size()));
  } else {
    protocol::fd::encode_sample(out.sample, bus_base_, node_, out.frames[out.frame_count - 1]);
  }
}

// Stuck and frozen hold what the previous sample carried for `length` samples, so every
// affected sample differs; true while this one holds.
bool FaultInjector::hold(std::size_t index, std::uint64_t k, bool fire, firmware::StepOutput& out) {
  const FaultSpec& f = faults_[index];
  const auto kind = static_cast<std::size_t>(f.kind);
  if (k >= active_until_[index] && fire) {
    active_until_[index] = k + f.length;
    ++counts_.events[kind];
    if (k == 0 && f.length == 1) ++counts_.unobservable[kind];
    if (f.kind == FaultKind::Stuck) {
      held_value_[index] = k == 0 ? protocol::axis_value(out.sample, f.axis) : last_axes_[f.axis];
    } else {
      frozen_counter_ = k == 0 ? out.sample.counter : last_counter_;
    }
  }
  if (k >= active_until_[index]) return false;
  ++counts_.samples[kind];
  if (f.kind == FaultKind::Stuck) {
    protocol::axis_value(out.sample, f.axis) = held_value_[index];
  } else {
    out.sample.counter = frozen_counter_;
  }
  return true;
}

// Applies the faults on values (stuck, frozen, outlier) and returns the frame faults that
// fired in `fired`. Every fault's trigger is drawn each tick, in table order.
FaultInjector::ValueFaults FaultInjector::apply_value_faults(std::uint64_t k, firmware::StepOutput& out, FiredFaults& fired) {
  ValueFaults done;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const FaultSpec& f = faults_[i];
    const bool fire = triggers(i, k);
    if (f.kind == FaultKind::Stuck || f.kind == FaultKind::Frozen) {
      if (hold(i, k, fire, out)) done.changed = true;
      continue;
    }
    if (!fire) continue;
    if (f.kind != FaultKind::Outlier) {
      fired[static_cast<std::size_t>(f.kind)] = &f;
      continue;
    }
    std::int32_t& value = protocol::axis_value(out.sample, f.axis);
    value = saturating_add(value, static_cast<std::int64_t>(f.size_fs * 2147483648.0));
    done.changed = true;
    done.outlier = true;
    ++counts_.events[static_cast<std::size_t>(FaultKind::Outlier)];
    ++counts_.samples[static_cast<std::size_t>(FaultKind::Outlier)];
    if (k == 0) ++counts_.unobservable[static_cast<std::size_t>(FaultKind::Outlier)];
  }
  return done;
}

// One frame-level fault per tick, by priority; the others that fired are neither applied nor
// counted (so the counts are exactly what a receiver can see).
FaultInjector::FrameFault FaultInjector::choose_frame_fault(const FiredFaults& fired, std::size_t sample_frames) {
  FrameFault fault;
  const FaultKind priority[] = {FaultKind::Drop, FaultKind::Corrupt, FaultKind::Reorder, FaultKind::Duplicate};
  for (FaultKind kind : priority) {
    const FaultSpec* f = fired[static_cast<std::size_t>(kind)];
    if (f == nullptr || (kind == FaultKind::Reorder && !held_back_.empty())) continue;
    fault.drop = kind == FaultKind::Drop;
    fault.corrupt_bits = kind == FaultKind::Corrupt ? f->bits : 0;
    fault.corrupt_frames = kind == FaultKind::Corrupt ? std::min<std::size_t>(f->frames, sample_frames) : 0;
    fault.reorder = kind == FaultKind::Reorder;
    fault.duplicate = kind == FaultKind::Duplicate;
    counts_.events[static_cast<std::size_t>(kind)] += kind == FaultKind::Corrupt ? fault.corrupt_frames : 1;
    ++counts_.samples[static_cast<std::size_t>(kind)];
    break;
  }
  return fault;
}

// What the receiver can see of a drop depends on the samples around: settled here and in drain().
void FaultInjector::settle_drop(bool drop) {
  if (!drop) {
    any_sent_ = true;
    trailing_drops_ = 0;
  } else if (any_sent_) {
    ++trailing_drops_;
  } else {
    ++counts_.unobservable[static_cast<std::size_t>(FaultKind::Drop)];
  }
}

// This tick's frames: INFO (never faulted), the sample unless dropped (twice when duplicated,
// held back when reordered), then the sample held back on the tick before.
void FaultInjector::queue_frames(const firmware::StepOutput& out, std::size_t first_sample_frame, const FrameFault& fault,
                                 TickFrames& now) {
  for (std::size_t i = 0; i < first_sample_frame; ++i) now.push(out.frames[i]);
  const std::vector<protocol::CanFrame> previous = std::move(held_back_);
  held_back_.clear();
  if (!fault.drop) {
    for (std::size_t copy = 0; copy < (fault.duplicate ? 2U : 1U); ++copy) {
      for (std::size_t i = first_sample_frame; i < out.frame_count; ++i) {
        if (fault.reorder) {
          held_back_.push_back(out.frames[i]);
        } else {
          now.push(out.frames[i]);
        }
      }
    }
  }
  for (const auto& frame : previous) now.push(frame);
}

void FaultInjector::apply(std::uint64_t k, firmware::StepOutput& out, TickFrames& now) {
  now.count = 0;
  now.delay_ns = 0;
  const std::size_t sample_frames = protocol::frame_format(firmware::frame_format_of(encoding_)).frames_per_sample;
  const std::size_t first_sample_frame = out.frame_count - sample_frames;
  FiredFaults fired{};
  const ValueFaults values = apply_value_faults(k, out, fired);
  const FrameFault fault = choose_frame_fault(fired, sample_frames);
  if (const FaultSpec* f = fired[static_cast<std::size_t>(FaultKind::Delay)]; f != nullptr && !fault.drop) {
    now.delay_ns = f->delay_ns;
    ++counts_.events[static_cast<std::size_t>(FaultKind::Delay)];
    ++counts_.samples[static_cast<std::size_t>(FaultKind::Delay)];
    if (!paced_) ++counts_.unobservable[static_cast<std::size_t>(FaultKind::Delay)];
  }
  settle_drop(fault.drop);
  last_reordered_ = fault.reorder;
  last_outlier_ = values.outlier && k > 0;
  if (values.changed) encode_sample(out);
  if (fault.corrupt_bits > 0) corrupt(&out.frames[first_sample_frame], sample_frames, fault.corrupt_frames, fault.corrupt_bits);
  last_counter_ = out.sample.counter;
  for (std::size_t axis = 0; axis < 6; ++axis) last_axes_[axis] = protocol::axis_value(out.sample, axis);
  queue_frames(out, first_sample_frame, fault, now);
}

void FaultInjector::corrupt(protocol::CanFrame* first, std::size_t count, std::size_t frames, unsigned bits) {
  static_assert(protocol::classic::kFramesPerSample == 3);
  std::array<std::size_t, protocol::classic::kFramesPerSample> order{0, 1, 2};
  // One frame: a single draw of which, so that a seed's single-frame runs (the figures in the
  // docs) keep their frames; more: a shuffle.
  if (frames == 1) {
    order[0] = std::uniform_int_distribution<std::size_t>(0, count - 1)(random_);
  } else {
    std::shuffle(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(count), random_);
  }
  for (std::size_t n = 0; n < frames; ++n) {
    // Distinct bits anywhere in the frame's data (counter and CRC included).
    protocol::CanFrame& frame = first[order[n]];
    std::vector<std::size_t> positions(frame.length * 8U);
    for (std::size_t i = 0; i < positions.size(); ++i) positions[i] = i;
    std::shuffle(positions.begin(), positions.end(), random_);
    for (std::size_t b = 0; b < bits && b < positions.size(); ++b) {
      frame.data[positions[b] / 8] = static_cast<std::uint8_t>(frame.data[positions[b] / 8] ^ (1U << (positions[b] % 8)));
    }
  }
}

void FaultInjector::drain(TickFrames& now) {
  counts_.unobservable[static_cast<std::size_t>(FaultKind::Drop)] += trailing_drops_;
  if (last_reordered_) ++counts_.unobservable[static_cast<std::size_t>(FaultKind::Reorder)];
  if (last_outlier_) ++counts_.unobservable[static_cast<std::size_t>(FaultKind::Outlier)];
  trailing_drops_ = 0;
  last_reordered_ = last_outlier_ = false;
  now.count = 0;
  now.delay_ns = 0;
  for (const auto& frame : held_back_) now.push(frame);
  held_back_.clear();
}

}  // namespace vimu::boards::linux_board
