#pragma once
// Frames from one bus (any mix of nodes, classic and FD) to verified SI samples.
// Each node gets a classic reassembler and an FD receiver; samples are converted with the
// scales the node announced in INFO, or with a fallback description from configuration.
// A sample that arrives before any scale is known is counted, never guessed.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>

#include "vimu/host/units.hpp"
#include "vimu/protocol/can_frame.hpp"
#include "vimu/protocol/classic_reassembler.hpp"
#include "vimu/protocol/fd.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu::host {

enum class WireResolution : std::uint8_t { Classic16, Fd32 };

struct DecodedSample {
  std::uint8_t node = 0;
  WireResolution resolution = WireResolution::Classic16;
  protocol::SampleRecord raw;
  ImuSampleSi si;
};

class BusDecoder {
 public:
  struct Options {
    std::uint16_t bus_base = protocol::kDefaultBusBaseId;
    std::uint16_t node_mask = 0xFFFF;                     // bit n: decode node n
    std::optional<protocol::DeviceInfo> fallback_info;    // scales before/without INFO
  };
  using SampleCallback = std::function<void(const DecodedSample&)>;

  BusDecoder(Options options, SampleCallback on_sample);

  protocol::FrameVerdict push(const protocol::CanFrame& frame);
  void finish();  // end of stream: flush incomplete groups

  const protocol::ReceiverCounters& classic_counters(std::uint8_t node) const { return classic_[node].counters(); }
  const protocol::ReceiverCounters& fd_counters(std::uint8_t node) const { return fd_[node].counters(); }
  std::uint64_t samples_without_scale(std::uint8_t node) const { return without_scale_[node]; }
  std::uint64_t foreign_frames() const { return foreign_frames_; }
  // Nodes that sent at least one vimu frame (verdict other than Foreign).
  std::uint16_t active_nodes() const { return active_nodes_; }
  const protocol::DeviceInfo* info(std::uint8_t node) const;

 private:
  void deliver(std::uint8_t node, WireResolution resolution, const protocol::SampleRecord& raw);
  void drain_classic(std::uint8_t node);

  Options options_;
  SampleCallback on_sample_;
  std::array<protocol::classic::Reassembler, protocol::kMaxNodes> classic_;
  std::array<protocol::fd::Receiver, protocol::kMaxNodes> fd_;
  std::array<std::uint64_t, protocol::kMaxNodes> without_scale_{};
  std::uint64_t foreign_frames_ = 0;
  std::uint16_t active_nodes_ = 0;
};

}  // namespace vimu::host
