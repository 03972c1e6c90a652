// Golden vectors both ways, and every single-bit flip of every golden frame rejected: RATE,
// ACCEL and INFO by their CRC-8, TIME (and RATE or ACCEL frames that a corruption resealed) by
// the sample check, which also catches every error of up to 3 bits in the 22 bytes it covers.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <vector>
#include <utility>

#include "golden_vectors.hpp"
#include "vimu/protocol/classic.hpp"
#include "vimu/protocol/classic_assembler.hpp"
#include "vimu/protocol/fd.hpp"
#include "vimu/protocol/serial.hpp"

namespace vimu {
namespace {

using protocol::CanFrame;
using protocol::FrameFormat;
using protocol::FrameKind;
using protocol::FrameVerdict;

const test::GoldenFile& golden() {
  static const test::GoldenFile file = test::load_golden();
  return file;
}

// The classic reduction restated from the spec: top 16 bits rounded half up, saturated;
// temperature to 1/16 degC in 12 bits; time to microseconds modulo 2^32; 8-bit counter.
protocol::SampleRecord classic_reduction(const protocol::SampleRecord& in) {
  auto reduce = [](std::int32_t q31) {
    const long long wire = std::clamp(
        (static_cast<long long>(q31) + 32768) / 65536 - (((static_cast<long long>(q31) + 32768) % 65536) < 0 ? 1 : 0), -32768LL, 32767LL);
    return static_cast<std::int32_t>(wire * 65536);
  };
  protocol::SampleRecord out;
  out.counter = in.counter % 256;
  out.sensor_time_ns = (in.sensor_time_ns / 1000 % 4294967296ULL) * 1000;
  for (std::size_t i = 0; i < 3; ++i) {
    out.gyro_fs_q31[i] = reduce(in.gyro_fs_q31[i]);
    out.accel_fs_q31[i] = reduce(in.accel_fs_q31[i]);
  }
  const int t = in.temperature_degc_q8 + 8;
  const int t16 = std::clamp(t >= 0 ? t / 16 : -((-t + 15) / 16), -2048, 2047);
  out.temperature_degc_q8 = static_cast<std::int16_t>(t16 * 16);
  out.status = in.status & 0x0F;
  return out;
}

TEST(GoldenClassic, EncoderProducesGoldenBytes) {
  for (const auto& g : golden().samples) {
    protocol::classic::SampleFrames frames;
    protocol::classic::encode_sample(g.sample, g.bus_base, g.node, frames);
    EXPECT_EQ(test::frame_bytes(frames[0]), g.rate) << g.name;
    EXPECT_EQ(test::frame_bytes(frames[1]), g.accel) << g.name;
    EXPECT_EQ(test::frame_bytes(frames[2]), g.time) << g.name;
    EXPECT_EQ(frames[0].id, g.bus_base + 16U * g.node + 0U);
    EXPECT_EQ(frames[1].id, g.bus_base + 16U * g.node + 1U);
    EXPECT_EQ(frames[2].id, g.bus_base + 16U * g.node + 2U);
  }
}

TEST(GoldenClassic, DecoderRecoversSample) {
  for (const auto& g : golden().samples) {
    protocol::classic::Assembler assembler(g.node, g.bus_base);
    const std::uint16_t base = static_cast<std::uint16_t>(g.bus_base + 16U * g.node);
    EXPECT_EQ(assembler.push(test::make_frame(base + 0U, g.rate, FrameFormat::Classic)), FrameVerdict::Accepted);
    EXPECT_EQ(assembler.push(test::make_frame(base + 1U, g.accel, FrameFormat::Classic)), FrameVerdict::Accepted);
    EXPECT_EQ(assembler.push(test::make_frame(base + 2U, g.time, FrameFormat::Classic)), FrameVerdict::Accepted);
    protocol::StreamEvent event;
    ASSERT_TRUE(assembler.pop(event)) << g.name;
    EXPECT_EQ(event.kind, protocol::StreamEventKind::Sample);
    EXPECT_EQ(event.sample, classic_reduction(g.sample)) << g.name;
    EXPECT_FALSE(assembler.pop(event));
  }
}

TEST(GoldenFd, BothWays) {
  for (const auto& g : golden().samples) {
    CanFrame frame;
    protocol::fd::encode_sample(g.sample, g.bus_base, g.node, frame);
    EXPECT_EQ(test::frame_bytes(frame), g.fd) << g.name;
    EXPECT_EQ(frame.id, g.bus_base + 16U * g.node + 4U);
    protocol::fd::Assembler assembler(g.node, g.bus_base);
    ASSERT_EQ(assembler.push(test::make_frame(frame.id, g.fd, FrameFormat::Fd)), FrameVerdict::Accepted);
    protocol::StreamEvent event;
    ASSERT_TRUE(assembler.pop(event));
    protocol::SampleRecord expected = g.sample;
    expected.status &= 0x0F;
    EXPECT_EQ(event.sample, expected) << g.name;
  }
}

TEST(GoldenSerial, BothWays) {
  for (const auto& g : golden().samples) {
    CanFrame frame;
    protocol::fd::encode_sample(g.sample, g.bus_base, g.node, frame);
    std::uint8_t wire[protocol::serial::kMaxWireBytes];
    const std::size_t size = protocol::serial::encode_packet(frame, wire, sizeof wire);
    EXPECT_EQ(std::vector<std::uint8_t>(wire, wire + size), g.serial) << g.name;
    protocol::serial::Decoder decoder;
    CanFrame out;
    int frames = 0;
    for (std::uint8_t byte : g.serial) frames += decoder.push(byte, out) ? 1 : 0;
    ASSERT_EQ(frames, 1) << g.name;
    EXPECT_EQ(out.id, frame.id);
    EXPECT_EQ(test::frame_bytes(out), g.fd);
  }
}

TEST(GoldenInfo, BothWays) {
  for (const auto& g : golden().infos) {
    protocol::classic::Assembler assembler(g.node, g.bus_base);
    protocol::DeviceInfo merged;
    std::uint8_t pages = 0;
    for (std::uint8_t page = 0; page < protocol::classic::kInfoPageCount; ++page) {
      CanFrame frame;
      protocol::classic::encode_info_page(g.info, page, static_cast<std::uint8_t>(g.info_counter + page), g.bus_base, g.node, frame);
      EXPECT_EQ(test::frame_bytes(frame), g.pages[page]) << g.name << " page " << int{page};
      EXPECT_EQ(assembler.push(test::make_frame(frame.id, g.pages[page], FrameFormat::Classic)), FrameVerdict::Accepted);
      protocol::StreamEvent event;
      ASSERT_TRUE(assembler.pop(event));
      ASSERT_EQ(event.kind, protocol::StreamEventKind::Info);
      pages = static_cast<std::uint8_t>(pages | protocol::classic::merge_info_page(event.frame, merged));
    }
    EXPECT_EQ(pages, 7U);
    EXPECT_EQ(merged, g.info) << g.name;

    CanFrame frame;
    protocol::fd::encode_info(g.info, g.info_counter, g.bus_base, g.node, frame);
    EXPECT_EQ(test::frame_bytes(frame), g.fd) << g.name;
    protocol::fd::Assembler fd_assembler(g.node, g.bus_base);
    EXPECT_EQ(fd_assembler.push(test::make_frame(frame.id, g.fd, FrameFormat::Fd)), FrameVerdict::Accepted);
    protocol::StreamEvent event;
    ASSERT_TRUE(fd_assembler.pop(event));
    ASSERT_EQ(event.kind, protocol::StreamEventKind::Info);
    EXPECT_EQ(protocol::fd::read_info(event.frame), g.info);
    std::uint8_t wire[protocol::serial::kMaxWireBytes];
    const std::size_t size = protocol::serial::encode_packet(frame, wire, sizeof wire);
    EXPECT_EQ(std::vector<std::uint8_t>(wire, wire + size), g.serial) << g.name;
  }
}

struct GoldenClassicFrame {
  std::string label;
  std::uint16_t bus_base;
  std::uint32_t id;
  std::vector<std::uint8_t> bytes;
};

std::vector<GoldenClassicFrame> all_classic_frames() {
  std::vector<GoldenClassicFrame> frames;
  for (const auto& g : golden().samples) {
    const std::uint32_t base = g.bus_base + 16U * g.node;
    frames.push_back({g.name + " RATE", g.bus_base, base, g.rate});
    frames.push_back({g.name + " ACCEL", g.bus_base, base + 1U, g.accel});
    // TIME carries the sample check, not a CRC-8: its flips are tested with its sample below.
  }
  for (const auto& g : golden().infos) {
    for (std::size_t page = 0; page < g.pages.size(); ++page) {
      frames.push_back({g.name + " INFO" + std::to_string(page), g.bus_base, g.bus_base + 16U * g.node + 3U, g.pages[page]});
    }
  }
  return frames;
}

// Does the frame's CRC also fit some other classic vimu id? (Then a flip may be reported
// as corrupted instead of misrouted: the 8-bit CRC cannot tell them apart.)
bool crc_fits_other_vimu_id(const CanFrame& frame, std::uint16_t bus_base, std::uint32_t exclude) {
  for (std::uint32_t node = 0; node < 16; ++node) {
    for (std::uint32_t kind = 0; kind < 4; ++kind) {
      const std::uint32_t id = bus_base + 16U * node + kind;
      if (id != exclude && id != frame.id && protocol::classic::frame_crc(id, frame.data.data()) == frame.data[0]) {
        return true;
      }
    }
  }
  return false;
}

TEST(BitFlips, EveryClassicPayloadBitFlipIsRejected) {
  std::size_t flips = 0;
  for (const auto& g : all_classic_frames()) {
    for (std::size_t bit = 0; bit < 64; ++bit) {
      CanFrame frame = test::make_frame(g.id, g.bytes, FrameFormat::Classic);
      frame.data[bit / 8] = static_cast<std::uint8_t>(frame.data[bit / 8] ^ (1U << (bit % 8)));
      const auto check = protocol::classic::check_frame(frame, g.bus_base);
      EXPECT_TRUE(check.verdict == FrameVerdict::Corrupted || check.verdict == FrameVerdict::Misrouted)
          << g.label << " bit " << bit << " verdict " << protocol::frame_verdict_name(check.verdict);
      ++flips;
    }
  }
  EXPECT_EQ(flips, all_classic_frames().size() * 64);
}

// A TIME frame's final verdict: push's, or (a TIME waiting for its RATE and ACCEL) the
// Rejected event's once the stream ends.
FrameVerdict final_time_verdict(protocol::classic::Assembler& assembler, FrameVerdict pushed) {
  assembler.finish();
  for (protocol::StreamEvent event; assembler.pop(event);) {
    if (event.kind == protocol::StreamEventKind::Rejected) return event.verdict;
  }
  return pushed;
}

TEST(BitFlips, EveryClassicIdBitFlipIsRejectedAndMisroutesNamed) {
  for (const auto& g : all_classic_frames()) {
    for (std::size_t bit = 0; bit < 11; ++bit) {
      CanFrame frame = test::make_frame(g.id ^ (1U << bit), g.bytes, FrameFormat::Classic);
      const auto check = protocol::classic::check_frame(frame, g.bus_base);
      const auto seen = protocol::identify_id(g.bus_base, frame.id);
      const bool lands_on_classic_id = seen.valid && static_cast<std::uint8_t>(seen.kind) < 4;
      if (!lands_on_classic_id) {
        EXPECT_EQ(check.verdict, FrameVerdict::Foreign) << g.label << " id bit " << bit;
        continue;
      }
      if (seen.kind == FrameKind::Time) {
        // Taken for a TIME frame: it waits for a RATE and ACCEL that never come.
        protocol::classic::Assembler assembler(seen.node, g.bus_base);
        EXPECT_EQ(final_time_verdict(assembler, assembler.push(frame)), FrameVerdict::Unverified) << g.label << " id bit " << bit;
        continue;
      }
      ASSERT_NE(check.verdict, FrameVerdict::Accepted) << g.label << " id bit " << bit;
      if (check.verdict == FrameVerdict::Misrouted) {
        EXPECT_EQ(check.intended_id, g.id) << g.label << " id bit " << bit;
      } else {
        EXPECT_EQ(check.verdict, FrameVerdict::Corrupted);
        EXPECT_TRUE(crc_fits_other_vimu_id(frame, g.bus_base, g.id)) << g.label << " id bit " << bit;
      }
    }
  }
}

// RATE, ACCEL and TIME of a golden sample, as frames.
std::array<CanFrame, 3> golden_sample_frames(const test::GoldenSample& g) {
  const std::uint32_t base = g.bus_base + 16U * g.node;
  return {test::make_frame(base, g.rate, FrameFormat::Classic), test::make_frame(base + 1U, g.accel, FrameFormat::Classic),
          test::make_frame(base + 2U, g.time, FrameFormat::Classic)};
}

// Pushes the three frames in `order`; returns TIME's final verdict (from push, or from the
// Rejected event of a TIME that waited in vain) and whether a sample came out.
std::pair<FrameVerdict, bool> assemble(const test::GoldenSample& g, const std::array<CanFrame, 3>& frames,
                                       const std::array<std::size_t, 3>& order = {0, 1, 2}) {
  protocol::classic::Assembler assembler(g.node, g.bus_base);
  FrameVerdict time = FrameVerdict::Accepted;
  for (const std::size_t i : order) {
    const FrameVerdict verdict = assembler.push(frames[i]);
    if (i == 2) time = verdict;
  }
  assembler.finish();
  bool sample = false;
  for (protocol::StreamEvent event; assembler.pop(event);) {
    sample = sample || event.kind == protocol::StreamEventKind::Sample;
    if (event.kind == protocol::StreamEventKind::Rejected) time = event.verdict;
  }
  return {time, sample};
}

TEST(Reorder, ASampleWhoseTimeArrivesBeforeItsRateOrAccelIsWhole) {
  for (const auto& g : golden().samples) {
    for (const auto& order : {std::array<std::size_t, 3>{1, 2, 0}, {0, 2, 1}, {2, 0, 1}, {2, 1, 0}, {1, 0, 2}}) {
      EXPECT_EQ(assemble(g, golden_sample_frames(g), order), std::make_pair(FrameVerdict::Accepted, true))
          << g.name << " order " << order[0] << order[1] << order[2];
    }
  }
}

TEST(BitFlips, EveryTimeBitFlipFailsTheSampleCheck) {
  for (const auto& g : golden().samples) {
    ASSERT_EQ(assemble(g, golden_sample_frames(g)), std::make_pair(FrameVerdict::Accepted, true)) << g.name;
    for (std::size_t bit = 0; bit < 64; ++bit) {
      auto frames = golden_sample_frames(g);
      frames[2].data[bit / 8] = static_cast<std::uint8_t>(frames[2].data[bit / 8] ^ (1U << (bit % 8)));
      EXPECT_EQ(assemble(g, frames), std::make_pair(FrameVerdict::Corrupted, false)) << g.name << " TIME bit " << bit;
    }
  }
}

// A corruption of RATE or ACCEL that also fixed up its CRC-8 (what 1 in 256 random ones do).
TEST(BitFlips, ARateOrAccelFlipThatPassesItsCrc8FailsTheSampleCheck) {
  for (const auto& g : golden().samples) {
    for (std::size_t frame = 0; frame < 2; ++frame) {
      for (std::size_t bit = 8; bit < 64; ++bit) {
        auto frames = golden_sample_frames(g);
        CanFrame& f = frames[frame];
        f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8)));
        f.data[0] = protocol::classic::frame_crc(f.id, f.data.data());
        const auto [time, sample] = assemble(g, frames);
        // A flip of the counter leaves RATE+ACCEL unpaired: nothing to check TIME against.
        EXPECT_TRUE(time == FrameVerdict::Corrupted || (bit < 16 && time == FrameVerdict::Unverified))
            << g.name << " frame " << frame << " bit " << bit << " " << protocol::frame_verdict_name(time);
        EXPECT_FALSE(sample) << g.name << " frame " << frame << " bit " << bit;
      }
    }
  }
}

// The sample check has Hamming distance 5 over the 192 bits of its codeword (the 160 covered
// data bits of RATE, ACCEL and TIME, the 16 bits of the TIME id, and the 16 check bits): no error
// of 1 to 4 bits leaves it intact. The check is linear, so an error pattern goes unnoticed
// exactly when the XOR of its bits' effects is zero; with each bit's effect measured, weights
// 1-4 are excluded by: effects non-zero and distinct, pair sums distinct, none equal to an effect.
TEST(BitFlips, TheSampleCheckCatchesEveryErrorOfUpToFourBits) {
  const auto& g = golden().samples[1];
  const auto frames = golden_sample_frames(g);
  const std::uint16_t clean = protocol::classic::sample_crc(frames[0].data.data(), frames[1].data.data(), frames[2]);
  ASSERT_EQ(clean, protocol::classic::read_sample_crc(frames[2]));
  std::vector<std::uint32_t> effect;
  for (std::size_t frame = 0; frame < 3; ++frame) {
    for (std::size_t bit = frame == 2 ? 16 : 8; bit < 64; ++bit) {
      auto f = frames;
      f[frame].data[bit / 8] = static_cast<std::uint8_t>(f[frame].data[bit / 8] ^ (1U << (bit % 8)));
      effect.push_back(protocol::classic::sample_crc(f[0].data.data(), f[1].data.data(), f[2]) ^ clean);
    }
  }
  for (unsigned bit = 0; bit < 16; ++bit) {  // the TIME id's two bytes
    auto f = frames;
    f[2].id ^= 1U << bit;
    effect.push_back(protocol::classic::sample_crc(f[0].data.data(), f[1].data.data(), f[2]) ^ clean);
  }
  for (unsigned bit = 0; bit < 16; ++bit) effect.push_back(1U << bit);  // a flip of the carried check itself
  ASSERT_EQ(effect.size(), 192U);
  std::vector<std::uint32_t> singles(effect), pairs;
  std::sort(singles.begin(), singles.end());
  EXPECT_NE(singles.front(), 0U) << "a 1-bit error passes";
  EXPECT_EQ(std::adjacent_find(singles.begin(), singles.end()), singles.end()) << "a 2-bit error passes";
  for (std::size_t a = 0; a < effect.size(); ++a) {
    for (std::size_t b = a + 1; b < effect.size(); ++b) pairs.push_back(effect[a] ^ effect[b]);
  }
  std::sort(pairs.begin(), pairs.end());
  EXPECT_EQ(std::adjacent_find(pairs.begin(), pairs.end()), pairs.end()) << "a 4-bit error passes";
  std::vector<std::uint32_t> both;
  std::set_intersection(singles.begin(), singles.end(), pairs.begin(), pairs.end(), std::back_inserter(both));
  EXPECT_TRUE(both.empty()) << "a 3-bit error passes";
}

TEST(BitFlips, EveryFdBitFlipIsRejected) {
  std::vector<std::pair<std::uint32_t, const test::GoldenSample*>> frames;
  for (const auto& g : golden().samples) {
    const std::uint32_t id = g.bus_base + 16U * g.node + 4U;
    for (std::size_t bit = 0; bit < g.fd.size() * 8; ++bit) {
      CanFrame frame = test::make_frame(id, g.fd, FrameFormat::Fd);
      frame.data[bit / 8] = static_cast<std::uint8_t>(frame.data[bit / 8] ^ (1U << (bit % 8)));
      const auto check = protocol::fd::check_frame(frame, g.bus_base);
      EXPECT_TRUE(check.verdict == FrameVerdict::Corrupted || check.verdict == FrameVerdict::BadLayout) << g.name << " bit " << bit;
      // A flip is only ever "bad layout" if it leaves the CRC intact, which CRC-32C forbids.
      EXPECT_EQ(check.verdict, FrameVerdict::Corrupted);
    }
    for (std::size_t bit = 0; bit < 11; ++bit) {
      CanFrame frame = test::make_frame(id ^ (1U << bit), g.fd, FrameFormat::Fd);
      const auto check = protocol::fd::check_frame(frame, g.bus_base);
      const auto seen = protocol::identify_id(g.bus_base, frame.id);
      if (seen.valid && seen.kind == FrameKind::FdSample) {
        EXPECT_EQ(check.verdict, FrameVerdict::Misrouted) << g.name << " id bit " << bit;
        EXPECT_EQ(check.intended_id, id);
      } else if (seen.valid && seen.kind == FrameKind::FdInfo) {
        EXPECT_EQ(check.verdict, FrameVerdict::BadLength);
      } else {
        EXPECT_EQ(check.verdict, FrameVerdict::Foreign) << g.name << " id bit " << bit;
      }
    }
  }
}

TEST(BitFlips, EverySerialBitFlipYieldsNoAcceptedSample) {
  for (const auto& g : golden().samples) {
    for (std::size_t bit = 0; bit < g.serial.size() * 8; ++bit) {
      std::vector<std::uint8_t> wire = g.serial;
      wire[bit / 8] = static_cast<std::uint8_t>(wire[bit / 8] ^ (1U << (bit % 8)));
      protocol::serial::Decoder decoder;
      protocol::fd::Assembler assembler(g.node, g.bus_base);
      CanFrame frame;
      for (std::uint8_t byte : wire) {
        if (decoder.push(byte, frame)) {
          EXPECT_NE(assembler.push(frame), FrameVerdict::Accepted) << g.name << " serial bit " << bit;
        }
      }
    }
  }
}

}  // namespace
}  // namespace vimu
