// Coverage of the white noise from differences (host/motion) over many seeds: white noise,
// and white plus quantization noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vimu/host/motion/difference_noise.hpp"

namespace vimu::host::motion {
namespace {

struct Coverage {
  int covered_n = 0, covered_q = 0, identified_q = 0, not_white = 0, runs = 0;
};

Coverage run(double sigma_white, double sigma_angle, int runs, std::size_t samples) {
  Coverage c;
  const double tau0 = 0.005;
  for (int seed = 0; seed < runs; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 7919 + 1);
    std::normal_distribution<double> normal(0, 1);
    DifferenceNoise noise;
    double previous_angle = sigma_angle * normal(rng);
    for (std::size_t k = 0; k < samples; ++k) {
      const double angle = sigma_angle * normal(rng);
      noise.push(std::llround(sigma_white * normal(rng) + angle - previous_angle));
      previous_angle = angle;
    }
    const DifferenceNoiseEstimate e = noise.estimate(tau0, 1.0);
    // Rounding to integers adds 1/12 to the white variance.
    const double n = std::sqrt((sigma_white * sigma_white + 1.0 / 12) * tau0), q = sigma_angle * tau0;
    c.covered_n += e.white.low <= n && n <= e.white.high ? 1 : 0;
    c.identified_q += e.quantization.identified ? 1 : 0;
    c.not_white += e.white_near_nyquist ? 0 : 1;
    c.covered_q += e.quantization.identified && e.quantization.low <= q && q <= e.quantization.high ? 1 : 0;
    ++c.runs;
  }
  return c;
}

TEST(DifferenceNoiseStatistics, WhiteNoiseIntervalsCoverNinetyFivePercent) {
  const Coverage c = run(40, 0, 400, 50000);
  EXPECT_GE(c.covered_n, 0.92 * c.runs);
  EXPECT_LE(c.covered_n, 0.985 * c.runs);
  EXPECT_LE(c.identified_q, 0.05 * c.runs);  // no Q: found in about 2.5 % of runs (one-sided test)
  EXPECT_LE(c.not_white, 2);                 // a 5e-4 false alarm: 0.2 expected in 400 runs
}

TEST(DifferenceNoiseStatistics, WhiteAndQuantizationIntervalsCoverNinetyFivePercent) {
  const Coverage c = run(40, 60, 400, 50000);
  EXPECT_EQ(c.identified_q, c.runs);
  EXPECT_GE(c.covered_n, 0.92 * c.runs);
  EXPECT_LE(c.covered_n, 0.985 * c.runs);
  EXPECT_GE(c.covered_q, 0.92 * c.runs);
  EXPECT_LE(c.covered_q, 0.985 * c.runs);
}

}  // namespace
}  // namespace vimu::host::motion
