#pragma once
// Frames from one bus (any mix of nodes, classic and FD) to verified SI samples. Per node
// and encoding: an assembler (frame checks, grouping; protocol/) and a stream guard (the
// sequence, restarts, implausible frames; host/stream/). Samples are converted with the
// scales the node announced in INFO, or with a fallback description from configuration.
// A sample that arrives before any scale is known is counted, never guessed.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "vimu/host/stream/stream_guard.hpp"
#include "vimu/host/units.hpp"
#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/classic_assembler.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::host {

enum class WireResolution : std::uint8_t { Classic16, Fd32 };

struct DecodedSample {
  std::uint8_t node = 0;
  WireResolution resolution = WireResolution::Classic16;
  protocol::SampleRecord raw;
  ImuSampleSi si;
  std::int64_t sensor_time_ns = 0;   // unwrapped by the stream guard; increasing within an epoch
  std::int64_t receive_time_ns = 0;  // of the frame that completed the sample
  std::uint32_t epoch = 0;           // sender restarts before this sample
};

class BusDecoder {
 public:
  struct Options {
    std::uint16_t bus_base = protocol::kDefaultBusBaseId;
    std::uint16_t node_mask = 0xFFFF;                   // bit n: decode node n
    std::optional<protocol::DeviceInfo> fallback_info;  // scales before/without INFO
    stream::GuardOptions guard;
  };
  using SampleCallback = std::function<void(const DecodedSample&)>;

  BusDecoder(Options options, SampleCallback on_sample);
  BusDecoder(const BusDecoder&) = delete;
  BusDecoder& operator=(const BusDecoder&) = delete;

  // The frame-level verdict; frames that pass it get their final verdict from the stream
  // guard (counters() hold the final verdicts).
  protocol::FrameVerdict push(const protocol::CanFrame& frame, std::int64_t receive_time_ns = 0);
  void finish();  // end of stream: flush what is held

  const stream::StreamGuard& guard(std::uint8_t node, protocol::FrameFormat format) const {
    return format == protocol::FrameFormat::Classic ? *classic_guards_[node] : *fd_guards_[node];
  }
  const protocol::ReceiverCounters& classic_counters(std::uint8_t node) const { return classic_guards_[node]->counters(); }
  const protocol::ReceiverCounters& fd_counters(std::uint8_t node) const { return fd_guards_[node]->counters(); }
  std::uint64_t samples_without_scale(std::uint8_t node) const { return without_scale_[node]; }
  std::uint64_t foreign_frames() const { return foreign_frames_; }
  // Nodes that sent at least one vimu frame (verdict other than Foreign).
  std::uint16_t active_nodes() const { return active_nodes_; }
  const protocol::DeviceInfo* info(std::uint8_t node) const;

 private:
  void deliver(std::uint8_t node, WireResolution resolution, const stream::AcceptedSample& sample);

  Options options_;
  SampleCallback on_sample_;
  std::array<std::unique_ptr<protocol::classic::Assembler>, protocol::kMaxNodes> classic_;
  std::array<std::unique_ptr<protocol::fd::Assembler>, protocol::kMaxNodes> fd_;
  std::array<std::unique_ptr<stream::StreamGuard>, protocol::kMaxNodes> classic_guards_;
  std::array<std::unique_ptr<stream::StreamGuard>, protocol::kMaxNodes> fd_guards_;
  std::array<std::uint64_t, protocol::kMaxNodes> without_scale_{};
  std::uint64_t foreign_frames_ = 0;
  std::uint16_t active_nodes_ = 0;
};

}  // namespace vimu::host
