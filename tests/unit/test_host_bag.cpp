// vimu::host_bag alone (this program links only it): an MCAP bag of IMU messages read back by
// walking the records as the MCAP specification frames them (magic, opcode + length, chunks),
// not by vimu's writer; and a rosbag2 directory that exists and is not empty is refused.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "vimu/host/logging/bag_files.hpp"

#include "temp_dir.hpp"

namespace {

namespace logging = vimu::host::logging;

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr std::uint8_t kMessage = 0x05, kChunk = 0x06, kChannel = 0x04;

std::uint64_t little_endian(const std::uint8_t* bytes, std::size_t size) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < size; ++i) value |= std::uint64_t{bytes[i]} << (8 * i);
  return value;
}

struct Walk {
  std::size_t messages = 0, chunks = 0, channels = 0;
  std::vector<std::uint64_t> log_times;
};

// Counts records in [begin, end); recurses into uncompressed chunks.
void walk(const std::uint8_t* begin, const std::uint8_t* end, Walk& out) {
  while (begin + 9 <= end) {
    const std::uint8_t opcode = begin[0];
    const std::uint64_t length = little_endian(begin + 1, 8);
    const std::uint8_t* body = begin + 9;
    ASSERT_LE(body + length, end) << "a record runs past its container";
    if (opcode == kMessage) {
      ++out.messages;
      out.log_times.push_back(little_endian(body + 6, 8));  // channel u16, sequence u32, log_time u64
    } else if (opcode == kChannel) {
      ++out.channels;
    } else if (opcode == kChunk) {
      ++out.chunks;
      const std::uint64_t compression_length = little_endian(body + 28, 4);  // after 3 x u64 + u32
      ASSERT_EQ(compression_length, 0U) << "written uncompressed";
      const std::uint64_t records = little_endian(body + 32, 8);
      walk(body + 40, body + 40 + records, out);
    }
    begin = body + length;
  }
}

TEST(HostBag, AnMcapFileHoldsEveryImuMessageAsTheSpecificationFramesIt) {
  vimu::test::TempDir dir("vimu-host-bag");
  logging::BagOptions options;
  options.mcap = (dir.path / "imu.mcap").string();
  options.compression = "none";
  const auto bag = logging::open_bag(options);
  ASSERT_NE(bag, nullptr);
  const std::uint16_t channel = bag->imu_topic("/imu0", "imu0");
  for (int k = 0; k < 25; ++k) bag->imu(channel, 1'000'000'000 + k * 5'000'000LL, {0.01 * k, 0, 0}, {0, 0, 9.81});
  bag->close();
  logging::finish_bag(options, *bag);
  std::ifstream in(options.mcap, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 16U);
  EXPECT_EQ(std::memcmp(bytes.data(), kMagic, 8), 0);
  EXPECT_EQ(std::memcmp(bytes.data() + bytes.size() - 8, kMagic, 8), 0);
  Walk found;
  walk(bytes.data() + 8, bytes.data() + bytes.size() - 8, found);
  EXPECT_EQ(found.messages, 25U);
  EXPECT_GE(found.chunks, 1U);
  EXPECT_GE(found.channels, 1U);
  ASSERT_EQ(found.log_times.size(), 25U);
  EXPECT_EQ(found.log_times.front(), 1'000'000'000U);
  EXPECT_EQ(found.log_times.back(), 1'000'000'000U + 24 * 5'000'000U);
  EXPECT_EQ(bag->messages(), 25U);
}

TEST(HostBag, ARosbag2DirectoryThatHoldsFilesIsRefused) {
  vimu::test::TempDir dir("vimu-host-bag-dir");
  dir.file("other.txt", "someone else's\n");
  logging::BagOptions options;
  options.rosbag2 = dir.path.string();
  EXPECT_THROW(logging::open_bag(options), std::runtime_error);
  options.mcap = (dir.path / "x.mcap").string();
  EXPECT_THROW(logging::open_bag(options), std::runtime_error);  // both at once
}

}  // namespace
