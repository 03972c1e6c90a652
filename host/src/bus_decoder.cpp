#include "vimu/host/bus_decoder.hpp"

#include <utility>

namespace vimu::host {

BusDecoder::BusDecoder(Options options, SampleCallback on_sample) : options_(std::move(options)), on_sample_(std::move(on_sample)) {
  if (options_.fallback_info && options_.guard.fallback_rate_hz == 0) {
    options_.guard.fallback_rate_hz = options_.fallback_info->output_rate_hz;
  }
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    classic_[node] = std::make_unique<protocol::classic::Assembler>(node, options_.bus_base);
    fd_[node] = std::make_unique<protocol::fd::Assembler>(node, options_.bus_base);
    classic_guards_[node] = std::make_unique<stream::StreamGuard>(
        protocol::FrameFormat::Classic, options_.guard,
        [this, node](const stream::AcceptedSample& s) { deliver(node, WireResolution::Classic16, s); });
    fd_guards_[node] =
        std::make_unique<stream::StreamGuard>(protocol::FrameFormat::Fd, options_.guard,
                                              [this, node](const stream::AcceptedSample& s) { deliver(node, WireResolution::Fd32, s); });
  }
}

const protocol::DeviceInfo* BusDecoder::info(std::uint8_t node) const {
  if (const auto* info = fd_guards_[node]->info(); info != nullptr) return info;
  if (const auto* info = classic_guards_[node]->info(); info != nullptr) return info;
  if (options_.fallback_info) return &*options_.fallback_info;
  return nullptr;
}

void BusDecoder::deliver(std::uint8_t node, WireResolution resolution, const stream::AcceptedSample& accepted) {
  const protocol::DeviceInfo* scales = info(node);
  if (scales == nullptr) {
    ++without_scale_[node];
    return;
  }
  DecodedSample sample;
  sample.node = node;
  sample.resolution = resolution;
  sample.raw = accepted.raw;
  sample.si = to_si(accepted.raw, *scales);
  sample.si.sensor_time_s = static_cast<double>(accepted.sensor_time_ns) * 1e-9;
  sample.sensor_time_ns = accepted.sensor_time_ns;
  sample.receive_time_ns = accepted.receive_time_ns;
  sample.epoch = accepted.epoch;
  if (on_sample_) on_sample_(sample);
}

protocol::FrameVerdict BusDecoder::push(const protocol::CanFrame& frame, std::int64_t receive_time_ns) {
  const protocol::IdentifiedFrame seen = protocol::identify_id(options_.bus_base, frame.id);
  if (frame.extended || !seen.valid || !protocol::node_in_mask(options_.node_mask, seen.node)) {
    ++foreign_frames_;
    return protocol::FrameVerdict::Foreign;
  }
  active_nodes_ = static_cast<std::uint16_t>(active_nodes_ | (1U << seen.node));
  const bool fd = seen.kind == protocol::FrameKind::FdSample || seen.kind == protocol::FrameKind::FdInfo;
  stream::StreamGuard& guard = fd ? *fd_guards_[seen.node] : *classic_guards_[seen.node];
  const protocol::FrameVerdict verdict = fd ? fd_[seen.node]->push(frame) : classic_[seen.node]->push(frame);
  if (verdict != protocol::FrameVerdict::Accepted) {
    guard.reject_frame(verdict);
    return verdict;
  }
  protocol::StreamEvent event;
  if (fd) {
    while (fd_[seen.node]->pop(event)) guard.push(event, receive_time_ns);
  } else {
    while (classic_[seen.node]->pop(event)) guard.push(event, receive_time_ns);
  }
  return verdict;
}

void BusDecoder::finish() {
  for (std::uint8_t node = 0; node < protocol::kMaxNodes; ++node) {
    classic_[node]->finish();
    protocol::StreamEvent event;
    while (classic_[node]->pop(event)) classic_guards_[node]->push(event, 0);
    classic_guards_[node]->finish();
    fd_guards_[node]->finish();
  }
}

}  // namespace vimu::host
