// Coverage of the block likelihood's K interval where the record barely resolves K: the case
// of the still-periods Monte Carlo (four 600 s still runs, K crossing N near 500 s),
// where a fixed likelihood rise covered 98.4 % of 1,800 axis-seeds against the goal of 90-98 %.
// The seeds are fixed; each bound is one a 95 % interval meets with probability >= 99.8 %.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/block_means.hpp"

namespace vimu::host::allan {
namespace {

struct Coverage {
  int covered = 0, identified = 0, runs = 0;
};

// `runs` records, each kSegments still runs of kRunS seconds: white noise N plus random walk K,
// as integers of 1e-6 (a sensor's LSB), K refined with N known.
Coverage likelihood_coverage(double random_walk, int runs, std::uint64_t first_seed) {
  constexpr double kTau0 = 0.01, kWhiteNoise = 0.02, kLsb = 1e-6, kRunS = 600;
  constexpr int kSegments = 4;
  NoiseModel model;
  model.value[kWhite] = kWhiteNoise;
  Coverage c;
  for (int run = 0; run < runs; ++run) {
    std::mt19937_64 random(first_seed + static_cast<std::uint64_t>(run));
    std::normal_distribution<double> normal;
    std::vector<BlockSeries> segments;
    for (int s = 0; s < kSegments; ++s) {
      BlockMeans blocks;
      double bias = 0;
      for (int i = 0; i < static_cast<int>(kRunS / kTau0); ++i) {
        bias += random_walk * std::sqrt(kTau0) * normal(random);
        blocks.push(static_cast<std::int64_t>(std::llround((bias + kWhiteNoise / std::sqrt(kTau0) * normal(random)) / kLsb)));
      }
      segments.push_back(block_series(blocks, kLsb));
    }
    const LikelihoodEstimate k = random_walk_by_likelihood(segments, model, kTau0);
    if (!k.applied) continue;
    ++c.runs;
    c.covered += random_walk >= k.random_walk.low && random_walk <= k.random_walk.high ? 1 : 0;
    c.identified += k.random_walk.identified ? 1 : 0;
  }
  return c;
}

// K crossing N at 520 s, as the course set's gyroscope in 600 s still runs: identified in a
// few percent of records. 400 runs of a 95 % interval cover 366-392 (392: the goal's 98 %) with
// probability 99.8 % (binomial); the fixed rise covered 395, which has probability 5e-5.
TEST(RandomWalkCoverage, BelowTheRecordsResolutionCoversAtTheConfidence) {
  const double random_walk = std::sqrt(3.0) * 0.02 / 520;
  const Coverage c = likelihood_coverage(random_walk, 400, 1000);
  std::printf("K %.3g: covered %d of %d, identified %d\n", random_walk, c.covered, c.runs, c.identified);
  ASSERT_EQ(c.runs, 400);
  EXPECT_GE(c.covered, 366);
  EXPECT_LE(c.covered, 392);  // the goal's 98 %
}

// No random walk at all: the interval excludes K = 0 (wrongly) 5 % of the time (200 runs: 21
// or more with probability 0.12 %), and [0, bound] covers it otherwise.
TEST(RandomWalkCoverage, AbsentRandomWalkIsIdentifiedAtMostAtTheTestsLevel) {
  const Coverage c = likelihood_coverage(0, 200, 5000);
  std::printf("K 0: covered %d of %d, identified %d\n", c.covered, c.runs, c.identified);
  ASSERT_EQ(c.runs, 200);
  EXPECT_LE(c.identified, 20);
  EXPECT_EQ(c.covered, c.runs - c.identified);
}

}  // namespace
}  // namespace vimu::host::allan
