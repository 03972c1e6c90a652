// Bounded memory (label: statistics): 10^8 samples into the estimator at the default R;
// six such estimators (one per axis) stay under 1 MiB, and the state stops growing.
#include <gtest/gtest.h>

#include <vector>

#include "vimu/host/allan/streaming_allan.hpp"

namespace vimu::host::allan {
namespace {

TEST(AllanMemory, SixAxesUnderOneMebibyteForAHundredMillionSamples) {
  StreamingAllan estimator;  // default options
  std::vector<std::int64_t> block(1 << 16);
  std::uint64_t state = 1;
  std::size_t bytes_at_ten_million = 0;
  for (std::uint64_t pushed = 0; pushed < 100'000'000; pushed += block.size()) {
    for (auto& v : block) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      v = static_cast<std::int64_t>(state >> 48) - 32768;
    }
    estimator.push(block.data(), block.size());
    if (bytes_at_ten_million == 0 && estimator.samples() >= 10'000'000) bytes_at_ten_million = estimator.state_bytes();
  }
  const std::size_t six_axes = 6 * estimator.state_bytes();
  RecordProperty("six_axes_bytes", std::to_string(six_axes));
  std::printf("state after %llu samples: %zu bytes per axis, %zu for six axes\n", static_cast<unsigned long long>(estimator.samples()),
              estimator.state_bytes(), six_axes);
  EXPECT_GE(estimator.samples(), 100'000'000U);
  EXPECT_LT(six_axes, 1U << 20);
  // Growth from 10^7 to 10^8 samples is only the few new levels (log-spaced), not the data.
  EXPECT_LT(estimator.state_bytes(), bytes_at_ten_million + 16 * 1024);
  EXPECT_GT(estimator.estimates().back().cluster_size, 10'000'000U);
  // The block-mean history inside it still spans the whole series.
  const BlockMeans& blocks = estimator.block_means();
  EXPECT_LE(blocks.blocks() * blocks.block_length(), estimator.samples());
  EXPECT_GT(blocks.blocks() * blocks.block_length(), estimator.samples() / 2);
}

}  // namespace
}  // namespace vimu::host::allan
