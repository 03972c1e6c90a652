// Monte Carlo of the noise fit: emulate a static IMU (course profile, 200 Hz, 2 h, 32-bit
// output) for many seeds, estimate N and K per sensor with the joint fit and with the
// fixed-slope line method, and report interval coverage, RMS and mean relative errors, beside
// the Cramer-Rao bound for K (the smallest RMS error any unbiased estimator can have).
// Usage: allan_monte_carlo [seeds=200] [hours=2] [terms=all|NK] [fit levels per octave=1]
//                          [k=likelihood|gls] [first seed=1]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/host/allan/block_likelihood.hpp"
#include "vimu/host/allan/noise_fit.hpp"

namespace {

struct Tally {
  int runs = 0, n_covered = 0, k_covered = 0, k_identified = 0;
  double n_error2 = 0, k_error2 = 0, k_error = 0, line_n_error2 = 0, line_k_error2 = 0, line_k_error = 0;
  void add(double n, double n_low, double n_high, double k, double k_low, double k_high, bool identified, double line_n, double line_k,
           double true_n, double true_k) {
    ++runs;
    n_covered += (true_n >= n_low && true_n <= n_high) ? 1 : 0;
    k_covered += (true_k >= k_low && true_k <= k_high) ? 1 : 0;
    k_identified += identified ? 1 : 0;
    n_error2 += std::pow(n / true_n - 1, 2);
    k_error2 += std::pow(k / true_k - 1, 2);
    k_error += k / true_k - 1;
    line_n_error2 += std::pow(line_n / true_n - 1, 2);
    line_k_error2 += std::pow(line_k / true_k - 1, 2);
    line_k_error += line_k / true_k - 1;
  }
};

}  // namespace

int main(int argc, char** argv) {
  using namespace vimu;
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 200;
  const double hours = argc > 2 ? std::atof(argv[2]) : 2.0;
  const bool only_n_k = argc > 3 && std::strcmp(argv[3], "NK") == 0;
  const auto samples = static_cast<std::size_t>(hours * 3600 * 200);
  const double true_n[2] = {0.015, 0.019};
  const double true_k[2] = {5e-5, 5e-4};
  const double scale[2] = {2000 * M_PI / 180 / 2147483648.0, 8 * 9.80665 / 2147483648.0};
  host::allan::FitOptions options;
  if (only_n_k) options.enabled = {false, true, false, true, false};
  if (argc > 4) options.fit_levels_per_octave = static_cast<unsigned>(std::atoi(argv[4]));
  if (argc > 5) options.refine_random_walk = std::strcmp(argv[5], "gls") != 0;
  Tally tally[2];
  std::vector<std::int64_t> series[2] = {std::vector<std::int64_t>(samples), std::vector<std::int64_t>(samples)};
  const int first_seed = argc > 6 ? std::atoi(argv[6]) : 1;
  for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
    firmware::ImuConfig config = firmware::config_from_profile(*firmware::find_profile("course"));
    config.encoding = firmware::Encoding::Fd;
    config.seed = static_cast<std::uint64_t>(seed);
    firmware::ImuEmulator imu;
    if (imu.configure(config) != firmware::ConfigError::None) return 1;
    firmware::StepOutput out;
    for (std::size_t k = 0; k < samples; ++k) {
      imu.step(out);
      series[0][k] = out.sample.gyro_fs_q31[0];
      series[1][k] = out.sample.accel_fs_q31[0];
    }
    for (int sensor = 0; sensor < 2; ++sensor) {
      host::allan::StreamingAllan estimator;
      estimator.push(series[sensor].data(), samples);
      const std::vector<host::allan::BlockSeries> blocks{host::allan::block_series(estimator.block_means(), scale[sensor])};
      const auto fit = host::allan::fit_noise_model(estimator.estimates(), blocks, 1.0 / 200, scale[sensor], options);
      const auto line = host::allan::fixed_slope_line_method(fit.taus);
      const auto& n = fit.parameters[host::allan::kWhite];
      const auto& k = fit.parameters[host::allan::kRandomWalk];
      tally[sensor].add(n.estimate, n.low, n.high, k.estimate, k.low, k.high, k.identified, line.white_noise, line.random_walk,
                        true_n[sensor], true_k[sensor]);
    }
    if ((seed - first_seed + 1) % 20 == 0) std::fprintf(stderr, "%d seeds done\n", seed - first_seed + 1);
  }
  std::printf("course profile, static, 200 Hz, %.2g h, %d seeds from %d, fit terms: %s, K by %s\n", hours, seeds, first_seed,
              only_n_k ? "N, K" : "all five", options.refine_random_walk ? "block likelihood" : "variance-domain GLS");
  std::printf(
      "| sensor | N coverage | K coverage | K identified | N RMS err | K RMS err | K mean err | K bound | line N RMS | line K RMS | line K "
      "mean |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  const char* names[2] = {"gyro", "accel"};
  for (int sensor = 0; sensor < 2; ++sensor) {
    const Tally& t = tally[sensor];
    const double r = t.runs;
    const double bound = host::allan::random_walk_cramer_rao_relative(true_n[sensor], true_k[sensor], 1.0 / 200, samples, true);
    std::printf("| %s | %.1f %% | %.1f %% | %.1f %% | %.3f %% | %.1f %% | %+.1f %% | %.1f %% | %.2f %% | %.1f %% | %+.1f %% |\n",
                names[sensor], 100 * t.n_covered / r, 100 * t.k_covered / r, 100 * t.k_identified / r, 100 * std::sqrt(t.n_error2 / r),
                100 * std::sqrt(t.k_error2 / r), 100 * t.k_error / r, 100 * bound, 100 * std::sqrt(t.line_n_error2 / r),
                100 * std::sqrt(t.line_k_error2 / r), 100 * t.line_k_error / r);
  }
  return 0;
}
