// CRCs against bit-by-bit references and catalogue check values; COBS against published
// examples and a property check on random packets.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "vimu/protocol/byte_order.hpp"
#include "vimu/protocol/cobs.hpp"
#include "vimu/protocol/crc.hpp"

namespace vimu {
namespace {

std::uint8_t crc8_bitwise(const std::vector<std::uint8_t>& data) {
  std::uint8_t crc = 0xFF;
  for (std::uint8_t byte : data) {
    crc ^= byte;
    for (int i = 0; i < 8; ++i) crc = (crc & 0x80) ? static_cast<std::uint8_t>((crc << 1) ^ 0x1D) : static_cast<std::uint8_t>(crc << 1);
  }
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

std::uint32_t crc32c_bitwise(const std::vector<std::uint8_t>& data) {
  std::uint32_t crc = 0xFFFFFFFFU;
  for (std::uint8_t byte : data) {
    crc ^= byte;
    for (int i = 0; i < 8; ++i) crc = (crc & 1U) ? (crc >> 1) ^ 0x82F63B78U : crc >> 1;
  }
  return ~crc;
}

TEST(Crc, CatalogueCheckValues) {
  const std::vector<std::uint8_t> check = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(protocol::Crc8SaeJ1850::compute(check.data(), check.size()), 0x4B);
  EXPECT_EQ(protocol::Crc32c::compute(check.data(), check.size()), 0xE3069283U);
}

TEST(Crc, TablesMatchBitwiseOnRandomData) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::uint8_t> data(rng() % 80);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng());
    EXPECT_EQ(protocol::Crc8SaeJ1850::compute(data.data(), data.size()), crc8_bitwise(data));
    EXPECT_EQ(protocol::Crc32c::compute(data.data(), data.size()), crc32c_bitwise(data));
  }
}

TEST(ByteOrder, LittleEndianRoundTrip) {
  std::uint8_t buffer[8] = {};
  protocol::store_le32(buffer, 0x11223344U);
  EXPECT_EQ(buffer[0], 0x44);
  EXPECT_EQ(buffer[3], 0x11);
  EXPECT_EQ(protocol::load_le32(buffer), 0x11223344U);
  protocol::store_le64(buffer, 0x0102030405060708ULL);
  EXPECT_EQ(buffer[0], 0x08);
  EXPECT_EQ(protocol::load_le64(buffer), 0x0102030405060708ULL);
  protocol::store_le16s(buffer, -2);
  EXPECT_EQ(protocol::load_le16s(buffer), -2);
}

std::vector<std::uint8_t> cobs_encode(const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out(protocol::cobs::max_encoded_size(in.size()));
  const std::size_t size = protocol::cobs::encode(in.data(), in.size(), out.data(), out.size());
  out.resize(size);
  return out;
}

// Examples from Cheshire & Baker's paper as tabulated in common references.
TEST(Cobs, PublishedExamples) {
  using V = std::vector<std::uint8_t>;
  EXPECT_EQ(cobs_encode(V{0x00}), (V{0x01, 0x01}));
  EXPECT_EQ(cobs_encode(V{0x00, 0x00}), (V{0x01, 0x01, 0x01}));
  EXPECT_EQ(cobs_encode(V{0x00, 0x11, 0x00}), (V{0x01, 0x02, 0x11, 0x01}));
  EXPECT_EQ(cobs_encode(V{0x11, 0x22, 0x00, 0x33}), (V{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(cobs_encode(V{0x11, 0x22, 0x33, 0x44}), (V{0x05, 0x11, 0x22, 0x33, 0x44}));
  EXPECT_EQ(cobs_encode(V{0x11, 0x00, 0x00, 0x00}), (V{0x02, 0x11, 0x01, 0x01, 0x01}));
  V run254(254);
  for (std::size_t i = 0; i < 254; ++i) run254[i] = static_cast<std::uint8_t>(i + 1);
  V expected254 = {0xFF};
  expected254.insert(expected254.end(), run254.begin(), run254.end());
  EXPECT_EQ(cobs_encode(run254), expected254);
  V run255 = {0x00};
  run255.insert(run255.end(), run254.begin(), run254.end());
  V expected255 = {0x01, 0xFF};
  expected255.insert(expected255.end(), run254.begin(), run254.end());
  EXPECT_EQ(cobs_encode(run255), expected255);
}

TEST(Cobs, RandomRoundTripHasNoZeroAndBoundedSize) {
  std::mt19937 rng(777);
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<std::uint8_t> data(1 + rng() % 600);
    const auto zero_percent = rng() % 100;
    for (auto& b : data) b = (rng() % 100 < zero_percent) ? 0 : static_cast<std::uint8_t>(1 + rng() % 255);
    const auto encoded = cobs_encode(data);
    ASSERT_FALSE(encoded.empty());
    EXPECT_LE(encoded.size(), data.size() + (data.size() + 253) / 254 + 1);
    for (std::uint8_t b : encoded) ASSERT_NE(b, 0);
    std::vector<std::uint8_t> decoded(data.size());
    const auto size = protocol::cobs::decode(encoded.data(), encoded.size(), decoded.data(), decoded.size());
    ASSERT_EQ(size, static_cast<std::ptrdiff_t>(data.size()));
    EXPECT_EQ(decoded, data);
  }
}

TEST(Cobs, MalformedInputRejected) {
  std::uint8_t out[16];
  const std::uint8_t zero_inside[] = {0x03, 0x11, 0x00};
  EXPECT_EQ(protocol::cobs::decode(zero_inside, 3, out, sizeof out), -1);
  const std::uint8_t past_end[] = {0x05, 0x11};
  EXPECT_EQ(protocol::cobs::decode(past_end, 2, out, sizeof out), -1);
  const std::uint8_t too_big[] = {0x05, 0x11, 0x22, 0x33, 0x44};
  EXPECT_EQ(protocol::cobs::decode(too_big, 5, out, 2), -1);
  std::uint8_t small[2];
  const std::uint8_t data[] = {1, 2, 3};
  EXPECT_EQ(protocol::cobs::encode(data, 3, small, sizeof small), 0U);
}

TEST(CobsStream, ResynchronizesAfterGarbageAndCountsIt) {
  protocol::cobs::StreamDecoder<16> decoder;
  const std::vector<std::uint8_t> packet = {0x11, 0x22, 0x00, 0x33};
  const auto encoded = cobs_encode(packet);
  std::vector<std::uint8_t> stream = {0x07, 0x42, 0x99};  // garbage: a COBS code pointing past the end
  stream.push_back(0x00);
  stream.insert(stream.end(), encoded.begin(), encoded.end());
  stream.push_back(0x00);
  stream.push_back(0x00);                        // an empty frame is ignored
  std::vector<std::uint8_t> oversize(40, 0x55);  // longer than the decoder takes
  stream.insert(stream.end(), oversize.begin(), oversize.end());
  stream.push_back(0x00);
  stream.insert(stream.end(), encoded.begin(), encoded.end());
  stream.push_back(0x00);
  int packets = 0;
  for (std::uint8_t b : stream) {
    if (decoder.push(b)) {
      ++packets;
      EXPECT_EQ(std::vector<std::uint8_t>(decoder.packet(), decoder.packet() + decoder.packet_size()), packet);
    }
  }
  EXPECT_EQ(packets, 2);
  EXPECT_EQ(decoder.counters().malformed, 1U);
  EXPECT_EQ(decoder.counters().oversize, 1U);
  EXPECT_EQ(decoder.counters().empty, 1U);
  EXPECT_EQ(decoder.counters().bytes_discarded, 3U + 40U);  // the garbage and the oversize run
}

}  // namespace
}  // namespace vimu

namespace vimu::protocol {
namespace {
// The nibble-table CRC-32C (the Cortex-M image's) against the byte table, on random frames.
TEST(Crc32c, NibbleTablesGiveTheByteTablesCrc) {
  std::uint64_t state = 88172645463325252ULL;
  for (int frame = 0; frame < 2000; ++frame) {
    std::uint8_t data[72];
    const std::size_t size = static_cast<std::size_t>(frame % 73);
    for (std::size_t i = 0; i < size; ++i) {
      state ^= state << 13U, state ^= state >> 7U, state ^= state << 17U;
      data[i] = static_cast<std::uint8_t>(state);
    }
    std::uint32_t by_table = Crc32c::kInit, by_nibbles = Crc32c::kInit;
    for (std::size_t i = 0; i < size; ++i) {
      by_table = crc_detail::crc32c_byte_by_table(by_table, data[i]);
      by_nibbles = crc_detail::crc32c_byte_by_nibbles(by_nibbles, data[i]);
    }
    ASSERT_EQ(by_table, by_nibbles) << "frame " << frame;
  }
}
}  // namespace
}  // namespace vimu::protocol
