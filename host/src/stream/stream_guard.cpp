#include "vimu/host/stream/stream_guard.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "vimu/protocol/frame_formats.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::host::stream {
namespace {

using protocol::FrameFormat;
using protocol::FrameKind;
using protocol::FrameVerdict;
using protocol::StreamEvent;
using protocol::StreamEventKind;

constexpr std::uint8_t kRateBit = protocol::kind_bit(FrameKind::Rate);
constexpr std::uint8_t kAccelBit = protocol::kind_bit(FrameKind::Accel);
constexpr std::uint8_t kTimeBit = protocol::kind_bit(FrameKind::Time);
constexpr std::uint8_t kFdSampleBit = protocol::kind_bit(FrameKind::FdSample);
// A temperature outside what any part is specified for (AEC-Q100 grade 1 is -40..125 degC).
constexpr std::int32_t kMinTemperatureQ8 = -55 * 256;
constexpr std::int32_t kMaxTemperatureQ8 = 125 * 256;
constexpr std::uint64_t kValueWarmupSteps = 64;
constexpr double kValueFloorQ31 = 64.0 * 65536.0;  // 64 classic LSB: never reject a step below this
// A die's temperature moves by at most a few degC per second: a 2 degC step between two samples
// (one or two periods apart) is held as a suspect, like a value jump.
constexpr std::int32_t kTemperatureStepQ8 = 2 * 256;
constexpr std::uint64_t kPeriodLearningSteps = 32;

std::uint8_t popcount3(std::uint8_t present) {
  return static_cast<std::uint8_t>(std::popcount(static_cast<unsigned>(present & (kRateBit | kAccelBit | kTimeBit))));
}

// Classic sensor time: signed difference of two 32-bit microsecond readings, in ns.
std::int64_t classic_delta_ns(std::uint64_t from_wire_ns, std::uint64_t to_wire_ns) {
  const auto from_us = static_cast<std::uint32_t>(from_wire_ns / 1000U);
  const auto to_us = static_cast<std::uint32_t>(to_wire_ns / 1000U);
  return static_cast<std::int64_t>(static_cast<std::int32_t>(to_us - from_us)) * 1000;
}

}  // namespace

const char* guard_state_name(GuardState state) {
  constexpr const char* kNames[] = {"searching", "locked", "confirming"};  // in GuardState's order
  const auto index = static_cast<std::size_t>(state);
  return index < std::size(kNames) ? kNames[index] : "?";
}

const char* implausible_reason_name(ImplausibleReason reason) {
  switch (reason) {
    case ImplausibleReason::Sequence:
      return "sequence";
    case ImplausibleReason::Time:
      return "time";
    case ImplausibleReason::Values:
      return "values";
    case ImplausibleReason::Flags:
      return "flags";
    case ImplausibleReason::Temperature:
      return "temperature";
    case ImplausibleReason::Info:
      return "info";
  }
  return "?";
}

StreamGuard::StreamGuard(FrameFormat format, GuardOptions options, Output output)
    : format_(format), options_(options), output_(std::move(output)) {
  options_.confirm_samples = static_cast<std::uint8_t>(std::clamp<unsigned>(options_.confirm_samples, 1U, kMaxChain));
}

std::uint64_t StreamGuard::counter_modulus() const { return protocol::counter_modulus(format_); }

std::int64_t StreamGuard::period_ns() const {
  std::int64_t nominal = 0;
  if (info_.adopted_valid && info_.adopted.output_rate_hz > 0) {
    nominal = 1'000'000'000 / info_.adopted.output_rate_hz;
  } else if (options_.fallback_rate_hz > 0) {
    nominal = 1'000'000'000 / options_.fallback_rate_hz;
  } else {
    nominal = learned_period_ns_;
  }
  if (have_main_ && epoch_steps_ >= kPeriodLearningSteps) {
    // The sender's own period (its clock may be off by a few hundred ppm), over the epoch.
    const std::int64_t learned = (main_.time_ns - epoch_first_.time_ns) / static_cast<std::int64_t>(epoch_steps_);
    if (nominal == 0 || std::llabs(learned - nominal) * 20 < nominal) return learned;
  }
  return nominal;
}

std::int64_t StreamGuard::tolerance_ns(std::uint64_t steps, std::int64_t period) const {
  const double base = static_cast<double>(period) * options_.time_tolerance_permille / 1000.0;
  const double drift = static_cast<double>(steps) * static_cast<double>(period) * options_.rate_tolerance_ppm * 1e-6;
  return static_cast<std::int64_t>(base + drift);
}

bool StreamGuard::follows(const Point& from, std::uint32_t counter, std::uint64_t wire_time_ns, std::uint64_t& steps,
                          std::int64_t& time_ns) const {
  const std::int64_t period = period_ns();
  if (format_ == FrameFormat::Fd) {
    const std::uint32_t counter_steps = counter - from.counter;
    if (counter_steps == 0 || counter_steps >= 0x80000000U || wire_time_ns <= from.wire_time_ns) return false;
    const std::uint64_t elapsed = wire_time_ns - from.wire_time_ns;
    if (elapsed > static_cast<std::uint64_t>(INT64_MAX / 2)) return false;
    const auto dt = static_cast<std::int64_t>(elapsed);
    if (period > 0) {
      const double error = static_cast<double>(dt) - static_cast<double>(counter_steps) * static_cast<double>(period);
      if (std::fabs(error) > static_cast<double>(tolerance_ns(counter_steps, period))) return false;
    }
    steps = counter_steps;
    time_ns = from.time_ns + dt;
    return true;
  }
  // Classic: an 8-bit counter, so the sensor time decides how many steps of 256 it went round.
  const std::int64_t dt = classic_delta_ns(from.wire_time_ns, wire_time_ns);
  if (dt <= 0) return false;
  const auto counter_steps = static_cast<std::int64_t>(static_cast<std::uint8_t>(counter - from.counter));
  std::int64_t n = counter_steps;
  if (period > 0) {
    const double turns = std::round((static_cast<double>(dt) / static_cast<double>(period) - static_cast<double>(n)) / 256.0);
    n += 256 * static_cast<std::int64_t>(turns);
  }
  if (n < 1) n += 256;
  if (period > 0) {
    const std::int64_t tolerance = std::min(tolerance_ns(static_cast<std::uint64_t>(n), period), period / 4);
    if (std::llabs(dt - n * period) > tolerance) return false;
  }
  steps = static_cast<std::uint64_t>(n);
  time_ns = from.time_ns + dt;
  return true;
}

bool StreamGuard::value_checks_active() const {
  return (format_ == FrameFormat::Classic || options_.value_checks_on_fd) && frames_since_crc_failure_ < options_.corruption_memory_frames;
}

bool StreamGuard::value_check(const protocol::SampleRecord& from, const protocol::SampleRecord& to, std::uint8_t& bad_kinds) const {
  bad_kinds = 0;
  for (std::size_t axis = 0; axis < 6; ++axis) {
    const std::int64_t a = protocol::axis_value(from, axis);
    const std::int64_t b = protocol::axis_value(to, axis);
    const double step = static_cast<double>(std::llabs(b - a));
    if (step > std::max(options_.value_step_factor * mean_step_q31_[axis], kValueFloorQ31)) {
      bad_kinds = static_cast<std::uint8_t>(bad_kinds | (format_ == FrameFormat::Fd ? kFdSampleBit : axis < 3 ? kRateBit : kAccelBit));
    }
  }
  if (std::abs(static_cast<std::int32_t>(to.temperature_degc_q8) - static_cast<std::int32_t>(from.temperature_degc_q8)) >
      kTemperatureStepQ8) {
    bad_kinds = static_cast<std::uint8_t>(bad_kinds | (format_ == FrameFormat::Fd ? kFdSampleBit : kTimeBit));
  }
  return bad_kinds == 0;
}

void StreamGuard::count_implausible(ImplausibleReason reason, std::uint64_t frames) {
  counters_.frames[static_cast<std::size_t>(FrameVerdict::Implausible)] += frames;
  reasons_[static_cast<std::size_t>(reason)] += frames;
}

void StreamGuard::reject_frame(FrameVerdict verdict) {
  counters_.count(verdict);
  if (verdict == FrameVerdict::Corrupted || verdict == FrameVerdict::Misrouted || verdict == FrameVerdict::BadLength) {
    frames_since_crc_failure_ = 0;
  }
}

void StreamGuard::push(const StreamEvent& event, std::int64_t receive_time_ns) {
  if (frames_since_crc_failure_ != UINT64_MAX) frames_since_crc_failure_ += event.frames;
  switch (event.kind) {
    case StreamEventKind::Info:
      on_info(event);
      break;
    case StreamEventKind::Fragment:
      on_fragment(event);
      break;
    case StreamEventKind::Sample:
      on_sample(event, receive_time_ns);
      break;
    case StreamEventKind::Rejected:  // a verdict that came after the frame was taken in
      reject_frame(event.verdict);
      break;
  }
}

// Checks one sample can pass alone: a temperature a device can have, saturation flags only
// with a value at full scale. A failure costs the frame that carries the field.
bool StreamGuard::basic_checks(const StreamEvent& event) {
  const protocol::SampleRecord& s = event.sample;
  ImplausibleReason reason = ImplausibleReason::Temperature;
  bool ok = s.temperature_degc_q8 >= kMinTemperatureQ8 && s.temperature_degc_q8 <= kMaxTemperatureQ8;
  if (ok) {
    const std::int32_t top = format_ == FrameFormat::Classic ? protocol::classic::wire_to_q31(INT16_MAX) : INT32_MAX;
    auto at_limit = [&](const std::array<std::int32_t, 3>& axes) {
      return std::any_of(axes.begin(), axes.end(), [&](std::int32_t v) { return v >= top || v == INT32_MIN; });
    };
    ok = ((s.status & protocol::kStatusGyroSaturated) == 0 || at_limit(s.gyro_fs_q31)) &&
         ((s.status & protocol::kStatusAccelSaturated) == 0 || at_limit(s.accel_fs_q31));
    reason = ImplausibleReason::Flags;
  }
  if (ok) return true;
  count_implausible(reason, 1);  // the TIME frame (classic) or the whole FD frame
  if (format_ == FrameFormat::Classic) {
    StreamEvent rest = event;
    rest.kind = StreamEventKind::Fragment;
    rest.present = static_cast<std::uint8_t>(kRateBit | kAccelBit);
    rest.frames = 2;
    on_fragment(rest);
  }
  return false;
}

void StreamGuard::on_fragment(const StreamEvent& event) {
  if (fragment_count_ == kMaxFragments) {
    count_implausible(ImplausibleReason::Sequence, fragments_[0].frames);
    std::move(fragments_.begin() + 1, fragments_.end(), fragments_.begin());
    --fragment_count_;
  }
  fragments_[fragment_count_++] = {event.counter, event.frames};
}

void StreamGuard::resolve_fragments(std::uint32_t from_counter, std::uint64_t steps) {
  const std::uint64_t modulus = counter_modulus();
  std::array<std::uint32_t, kMaxFragments> counted{};
  std::size_t counted_size = 0;
  std::uint64_t incomplete = 0;
  for (std::size_t i = 0; i < fragment_count_; ++i) {
    const Fragment& f = fragments_[i];
    const std::uint64_t distance = (static_cast<std::uint64_t>(f.counter) - from_counter) & (modulus - 1U);
    const bool in_gap = steps > 1 && distance >= 1 && (steps - 1 >= modulus || distance <= steps - 1);
    if (!in_gap) {
      count_implausible(ImplausibleReason::Sequence, f.frames);
      continue;
    }
    counters_.frames[static_cast<std::size_t>(FrameVerdict::Accepted)] += f.frames;
    if (std::find(counted.begin(), counted.begin() + static_cast<std::ptrdiff_t>(counted_size), f.counter) ==
        counted.begin() + static_cast<std::ptrdiff_t>(counted_size)) {
      counted[counted_size++] = f.counter;
      ++incomplete;
    }
  }
  fragment_count_ = 0;
  counters_.samples_incomplete += incomplete;
  if (steps > 1) counters_.samples_lost += steps - 1 - std::min(incomplete, steps - 1);
}

void StreamGuard::deliver(const Held& held, std::uint64_t steps) {
  if (steps > 0) resolve_fragments(main_.counter, steps);
  if (steps == 1 && have_main_) {
    // Typical step per axis (for the value checks): a running mean that a spike barely moves.
    const double weight = steps_seen_ < 1000 ? 1.0 / static_cast<double>(steps_seen_ + 1) : 1e-3;
    for (std::size_t axis = 0; axis < 6; ++axis) {
      const std::int64_t a = protocol::axis_value(main_raw_, axis);
      const std::int64_t b = protocol::axis_value(held.sample.raw, axis);
      const double step = static_cast<double>(std::llabs(b - a));
      double& mean = mean_step_q31_[axis];
      mean += weight * (std::min(step, steps_seen_ < kValueWarmupSteps ? step : 4 * mean) - mean);
    }
    ++steps_seen_;
  }
  main_ = held.point;
  main_raw_ = held.sample.raw;
  epoch_steps_ += steps;
  have_main_ = true;
  ++counters_.samples_complete;
  counters_.frames[static_cast<std::size_t>(FrameVerdict::Accepted)] += protocol::frame_format(format_).frames_per_sample;
  if (output_) output_(held.sample);
}

void StreamGuard::reject_suspect() {
  have_suspect_ = false;
  if (format_ == FrameFormat::Fd) {
    count_implausible(ImplausibleReason::Values, 1);
    return;
  }
  const std::uint8_t bad = popcount3(suspect_bad_kinds_);
  count_implausible(ImplausibleReason::Values, bad);
  StreamEvent rest;
  rest.kind = StreamEventKind::Fragment;
  rest.counter = suspect_.point.counter;
  rest.frames = static_cast<std::uint8_t>(protocol::classic::kFramesPerSample - bad);
  if (rest.frames > 0) on_fragment(rest);
}

void StreamGuard::follow_main(const Held& held, std::uint64_t steps) {
  if (have_suspect_) {
    std::uint8_t bad = 0;
    if (steps > suspect_steps_ && !value_check(main_raw_, held.sample.raw, bad) && value_check(suspect_.sample.raw, held.sample.raw, bad)) {
      // The suspect was a real change of level: the next sample agrees with it.
      have_suspect_ = false;
      if (candidate_.size > 0) discard_candidate();
      const Held suspect = suspect_;
      deliver(suspect, suspect_steps_);
      deliver(held, steps - suspect_steps_);
      return;
    }
    reject_suspect();  // a spike (the next sample is back), or a pair of corruptions
  }
  std::uint8_t bad = 0;
  if (value_checks_active() && steps <= 2 && steps_seen_ >= kValueWarmupSteps && !value_check(main_raw_, held.sample.raw, bad)) {
    have_suspect_ = true;
    suspect_ = held;
    suspect_steps_ = steps;
    suspect_bad_kinds_ = bad;
    return;
  }
  if (candidate_.size > 0) discard_candidate();  // judged against the stream as it was when they came
  deliver(held, steps);
}

void StreamGuard::discard_candidate() {
  for (std::size_t i = 0; i < candidate_.size; ++i) {
    const Held& held = candidate_.items[i];
    const std::uint64_t frames = protocol::frame_format(format_).frames_per_sample;
    bool behind = false;
    if (have_main_) {
      behind = format_ == FrameFormat::Fd ? held.point.wire_time_ns < main_.wire_time_ns
                                          : classic_delta_ns(main_.wire_time_ns, held.point.wire_time_ns) < 0;
    }
    if (behind) {
      counters_.frames[static_cast<std::size_t>(FrameVerdict::Reordered)] += frames;
    } else {
      count_implausible(ImplausibleReason::Sequence, frames);
    }
  }
  candidate_.size = 0;
  state_ = have_main_ ? GuardState::Locked : GuardState::Searching;
}

void StreamGuard::promote_candidate() {
  const Held first = candidate_.items[0];
  const bool switching = have_main_;
  bool restart = false;
  if (switching) {
    const bool went_back = format_ == FrameFormat::Fd ? first.point.wire_time_ns <= main_.wire_time_ns
                                                      : classic_delta_ns(main_.wire_time_ns, first.point.wire_time_ns) <= 0;
    restart = went_back || info_.has_proposal;
    if (restart) {
      ++epoch_;
      ++counters_.restarts;
      adopt_proposal();
    } else {
      ++counters_.resyncs;
    }
    if (have_suspect_) reject_suspect();
  }
  // Sensor time of the chain: FD carries 64-bit ns; classic continues the epoch across a
  // resync and starts from the wire value at a start or restart.
  std::int64_t base = static_cast<std::int64_t>(first.point.wire_time_ns);
  if (switching && !restart && format_ == FrameFormat::Classic) {
    base = main_.time_ns + classic_delta_ns(main_.wire_time_ns, first.point.wire_time_ns);
  }
  // What was pending before the chain: the old stream's last sample, cut short, or the
  // first sample of the new one (the receiver or the sender started mid-sample).
  const std::uint64_t modulus = counter_modulus();
  std::uint64_t partial = 0;
  for (std::size_t i = 0; i < fragment_count_; ++i) {
    const Fragment& f = fragments_[i];
    const bool old_tail = switching && ((static_cast<std::uint64_t>(f.counter) - main_.counter) & (modulus - 1U)) == 1U;
    const bool new_head = ((static_cast<std::uint64_t>(first.point.counter) - f.counter) & (modulus - 1U)) == 1U;
    if (old_tail || new_head) {
      counters_.frames[static_cast<std::size_t>(FrameVerdict::Accepted)] += f.frames;
      if (old_tail) {
        ++counters_.samples_incomplete;
      } else {
        ++partial;
      }
    } else {
      count_implausible(ImplausibleReason::Sequence, f.frames);
    }
  }
  fragment_count_ = 0;
  counters_.startup_partial += std::min<std::uint64_t>(partial, 1);
  state_ = GuardState::Locked;
  have_main_ = false;
  epoch_steps_ = 0;
  const std::size_t size = candidate_.size;
  candidate_.size = 0;
  for (std::size_t i = 0; i < size; ++i) {
    Held held = candidate_.items[i];
    held.point.time_ns += base;
    held.sample.sensor_time_ns = held.point.time_ns;
    held.sample.epoch = epoch_;
    if (i == 0) {
      epoch_first_ = held.point;
      deliver(held, 0);
    } else {
      deliver(held, held.steps);
    }
  }
}

void StreamGuard::on_sample(const StreamEvent& event, std::int64_t receive_time_ns) {
  if (!basic_checks(event)) return;
  Held held;
  held.sample.raw = event.sample;
  held.sample.receive_time_ns = receive_time_ns;
  held.sample.epoch = epoch_;
  held.point = {event.counter, event.time_ns, 0};
  std::uint64_t steps = 0;
  std::int64_t time_ns = 0;
  if (have_main_ && follows(main_, event.counter, event.time_ns, steps, time_ns)) {
    held.point.time_ns = time_ns;
    held.sample.sensor_time_ns = time_ns;
    held.steps = steps;
    follow_main(held, steps);
    return;
  }
  if (candidate_.size > 0 && follows(candidate_.back().point, event.counter, event.time_ns, steps, time_ns)) {
    if (period_ns() == 0)
      learned_period_ns_ = std::max<std::int64_t>(1, (time_ns - candidate_.back().point.time_ns) / static_cast<std::int64_t>(steps));
    held.point.time_ns = time_ns;  // relative to the chain's first sample until promoted
    held.steps = steps;
    candidate_.items[candidate_.size++] = held;
    if (candidate_.size >= options_.confirm_samples) promote_candidate();
    return;
  }
  if (candidate_.size > 0) discard_candidate();
  held.steps = 0;
  candidate_.items[0] = held;
  candidate_.size = 1;
  state_ = have_main_ ? GuardState::Confirming : GuardState::Searching;
  if (options_.confirm_samples <= 1) promote_candidate();
}

void StreamGuard::finish() {
  if (have_suspect_) reject_suspect();
  if (candidate_.size > 0) {
    if (candidate_.size >= 2 || !have_main_) {
      promote_candidate();
    } else {
      discard_candidate();
    }
  }
  const std::uint64_t modulus = counter_modulus();
  for (std::size_t i = 0; i < fragment_count_; ++i) {
    const Fragment& f = fragments_[i];
    if (have_main_ && ((static_cast<std::uint64_t>(f.counter) - main_.counter) & (modulus - 1U)) == 1U) {
      counters_.frames[static_cast<std::size_t>(FrameVerdict::Accepted)] += f.frames;
      ++counters_.samples_incomplete;  // the stream ended in the middle of a sample
    } else if (!have_main_) {
      counters_.frames[static_cast<std::size_t>(FrameVerdict::Accepted)] += f.frames;
      ++counters_.startup_partial;
    } else {
      count_implausible(ImplausibleReason::Sequence, f.frames);
    }
  }
  fragment_count_ = 0;
  if (info_.has_proposal) {
    count_implausible(ImplausibleReason::Info, info_.proposal_frames);
    info_.has_proposal = false;
    info_.proposal_frames = 0;
  }
}

}  // namespace vimu::host::stream
