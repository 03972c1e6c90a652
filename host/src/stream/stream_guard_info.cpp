// The stream guard's INFO handling: the device page a stream is read with, and how a changed
// page is believed (twice the same, or with a restart) or dropped.
#include "vimu/host/stream/stream_guard.hpp"

#include "vimu/protocol/frame_formats.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/fd.hpp"

namespace vimu::host::stream {

using protocol::FrameFormat;
using protocol::FrameVerdict;
using protocol::StreamEvent;

void StreamGuard::adopt_proposal() {
  if (!info_.has_proposal) return;
  info_.adopted = info_.proposal;
  info_.adopted_valid = true;
  counters_.frames[static_cast<std::size_t>(FrameVerdict::Accepted)] += info_.proposal_frames;
  ++counters_.info_changes;
  info_.has_proposal = false;
  info_.proposal_frames = 0;
  info_.proposal_pages = 0;
}

// INFO: the first complete one is adopted; later ones must agree. A page that differs is
// held as a proposal: adopted when the same page comes again the same (a new
// configuration), or with a restart; dropped (implausible) when the old content comes back.
void StreamGuard::on_info(const StreamEvent& event) {
  const bool classic = format_ == FrameFormat::Classic;
  std::uint8_t page_bit = 1;
  auto merged_into = [&](protocol::DeviceInfo base) {
    if (classic) {
      page_bit = protocol::classic::merge_info_page(event.frame, base);
      return base;
    }
    return protocol::fd::read_info(event.frame);
  };
  const auto all_pages = static_cast<std::uint8_t>((1U << protocol::frame_format(format_).info_frames) - 1U);
  std::size_t accepted = static_cast<std::size_t>(FrameVerdict::Accepted);
  if (!info_.adopted_valid) {
    info_.building = merged_into(info_.building);
    info_.building_pages = static_cast<std::uint8_t>(info_.building_pages | page_bit);
    counters_.frames[accepted] += 1;
    if (info_.building_pages == all_pages) {
      info_.adopted = info_.building;
      info_.adopted_valid = true;
    }
    return;
  }
  const protocol::DeviceInfo with_page = merged_into(info_.adopted);
  if (with_page == info_.adopted) {
    counters_.frames[accepted] += 1;
    if (info_.has_proposal && (info_.proposal_pages & page_bit) != 0) {
      count_implausible(ImplausibleReason::Info, info_.proposal_frames);  // the old content is back
      info_.has_proposal = false;
      info_.proposal_frames = 0;
      info_.proposal_pages = 0;
    }
    return;
  }
  if (info_.has_proposal) {
    const protocol::DeviceInfo with_proposal = merged_into(info_.proposal);
    if (with_proposal == info_.proposal && (info_.proposal_pages & page_bit) != 0) {
      ++info_.proposal_frames;
      adopt_proposal();  // the changed page came twice the same
      return;
    }
    if ((info_.proposal_pages & page_bit) != 0) {
      count_implausible(ImplausibleReason::Info, info_.proposal_frames);  // two different changes: believe neither
      info_.proposal = info_.adopted;
      info_.proposal_pages = 0;
      info_.proposal_frames = 0;
    }
    info_.proposal = merged_into(info_.proposal);
  } else {
    info_.proposal = with_page;
  }
  info_.has_proposal = true;
  info_.proposal_pages = static_cast<std::uint8_t>(info_.proposal_pages | page_bit);
  ++info_.proposal_frames;
}

}  // namespace vimu::host::stream
