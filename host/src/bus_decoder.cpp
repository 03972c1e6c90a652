#include "vimu/host/bus_decoder.hpp"

#include <utility>

namespace vimu::host {
namespace {

template <typename Receiver, std::size_t... I>
std::array<Receiver, sizeof...(I)> make_receivers(std::uint16_t bus_base, std::index_sequence<I...>) {
  return {Receiver(static_cast<std::uint8_t>(I), bus_base)...};
}

}  // namespace

BusDecoder::BusDecoder(Options options, SampleCallback on_sample)
    : options_(options),
      on_sample_(std::move(on_sample)),
      classic_(make_receivers<protocol::classic::Reassembler>(options.bus_base,
                                                              std::make_index_sequence<protocol::kMaxNodes>{})),
      fd_(make_receivers<protocol::fd::Receiver>(options.bus_base, std::make_index_sequence<protocol::kMaxNodes>{})) {
  if (options_.fallback_info) {
    for (auto& reassembler : classic_) reassembler.set_output_rate_hz(options_.fallback_info->output_rate_hz);
  }
}

const protocol::DeviceInfo* BusDecoder::info(std::uint8_t node) const {
  if (fd_[node].has_info()) return &fd_[node].info();
  if (classic_[node].has_info()) return &classic_[node].info();
  if (options_.fallback_info) return &*options_.fallback_info;
  return nullptr;
}

void BusDecoder::deliver(std::uint8_t node, WireResolution resolution, const protocol::SampleRecord& raw) {
  const protocol::DeviceInfo* scales = info(node);
  if (scales == nullptr) {
    ++without_scale_[node];
    return;
  }
  DecodedSample sample;
  sample.node = node;
  sample.resolution = resolution;
  sample.raw = raw;
  sample.si = to_si(raw, *scales);
  on_sample_(sample);
}

void BusDecoder::drain_classic(std::uint8_t node) {
  protocol::SampleRecord raw;
  while (classic_[node].pop(raw)) deliver(node, WireResolution::Classic16, raw);
}

protocol::FrameVerdict BusDecoder::push(const protocol::CanFrame& frame) {
  const protocol::IdentifiedFrame seen = protocol::identify_id(options_.bus_base, frame.id);
  if (frame.extended || !seen.valid || !protocol::node_in_mask(options_.node_mask, seen.node)) {
    ++foreign_frames_;
    return protocol::FrameVerdict::Foreign;
  }
  active_nodes_ = static_cast<std::uint16_t>(active_nodes_ | (1U << seen.node));
  if (seen.kind == protocol::FrameKind::FdSample || seen.kind == protocol::FrameKind::FdInfo) {
    protocol::SampleRecord raw;
    const protocol::FrameVerdict verdict = fd_[seen.node].push(frame, raw);
    if (verdict == protocol::FrameVerdict::Accepted && seen.kind == protocol::FrameKind::FdSample) {
      deliver(seen.node, WireResolution::Fd32, raw);
    }
    return verdict;
  }
  const protocol::FrameVerdict verdict = classic_[seen.node].push(frame);
  drain_classic(seen.node);
  return verdict;
}

void BusDecoder::finish() {
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    classic_[node].finish();
    drain_classic(node);
  }
}

}  // namespace vimu::host
