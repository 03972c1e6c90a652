#pragma once
// What vimu reports about a record's noise: the fit of each channel, the table, the JSON
// (nlohmann-json) and the two values per sensor a VIO config takes (vio_noise; the files
// themselves: vio/vio_files.hpp).
//
// Honest outputs: a term the data cannot identify is never written as a measured number,
// never as 0. In JSON its estimate is null beside its 95 % upper bound; in the table it is
// "not identified, < bound"; a VIO config gets the upper bound with a comment saying so, and
// a value with no bound at all stops the writer with the term's name. The VIO configs' two
// values per sensor come from the reported model (rule in vio_noise below).
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "vimu/host/io/record_reader.hpp"
#include "vimu/host/allan/model_fit.hpp"
#include "vimu/host/allan/noise_fit.hpp"
#include "vimu/host/motion/difference_noise.hpp"
#include "vimu/host/motion/noise_source.hpp"

namespace vimu::host::analysis {

using motion::NoiseSource;

// The fewest samples a full fit takes: four octaves of cluster sizes or more, each with an edf
// of at least 2 (at 64 samples the fit keeps no tau).
constexpr std::uint64_t kMinimumFitSamples = 100;

struct MotionReport {
  std::string mode = "still";  // still (taken as still) | detect (still periods found) | whole (not rates or forces) | reference
  double still_s = 0, moving_s = 0;
  std::uint64_t still_samples = 0;
  std::uint64_t still_runs = 0;
  std::uint64_t outside_reference = 0;          // samples outside the reference's time range (skipped)
  bool full_fit = true;                         // the full fit ran (there were still or residual samples)
  motion::DifferenceNoiseEstimate differences;  // N and Q while moving, always
  NoiseSource white_source = NoiseSource::FullFit;
};

struct ChannelReport {
  io::Channel channel;
  MotionReport motion;
  allan::FitResult fit;          // the textbook GLS fit (Q N B K R) and the measured taus
  allan::LineMethodResult line;  // kalibr_allan's fixed-slope read-off, for comparison
  allan::ModelFit model;         // the model reported (textbook when it fits, else extended)
};

// The textbook fit, then the model to report (allan::choose_model; `extended` false:
// the textbook one whatever its fit, e.g. when the user chose the terms), for one channel.
void fit_channel(ChannelReport& report, double rate_hz, bool extended = true);
// Which estimate the reported white noise comes from (motion::choose_white_source).
NoiseSource choose_white_source(const ChannelReport& report);
// The white noise reported: the differences' or the full fit's model term, as white_source says.
allan::ParameterEstimate reported_white(const ChannelReport& report);

// The still runs found (record times of their first and last samples; at most 1000 listed).
struct StillRuns {
  std::vector<std::pair<std::int64_t, std::int64_t>> listed;
  std::uint64_t count = 0;
};

// What the VIO files' two values per sensor are (--vio-walk, --vio-noise).
struct VioOptions {
  // fitted: the model's K (a bound on K where it is not identified), the other bias terms named
  // beside it; covering: the random walk that covers every slow term over 1 s .. horizon.
  bool covering_walk = false;
  // false: the white noise N, the fast terms named beside it; true: N with the fast terms.
  bool density_with_fast_terms = false;
  double horizon_s = 100;
};

// A VIO config's value: identified, or a 95 % upper bound (said so), with how it was formed.
struct VioValue {
  double value = 0;
  bool identified = false;
  std::string note;
};
struct VioAxis {
  std::string channel;
  VioValue noise_density, random_walk;
};
struct VioNoise {
  VioValue gyro_noise_density, gyro_random_walk, accel_noise_density, accel_random_walk;
  std::vector<VioAxis> axes;  // each analysed axis's values, of which the sensors' are the largest
  double rate_hz = 0;
  VioOptions options;
};
// Per axis, the reported model's terms split by time scale: fast (the record's rounding,
// Gauss-Markov processes with T < 1 s, sinusoids and oscillations from 1 Hz) and slow (random
// walk, bias instability, flicker, ramp, Gauss-Markov from 1 s, sinusoids and oscillations
// under 1 Hz). Noise density: N (identified, or its 95 % upper bound), with
// density_with_fast_terms sqrt(N^2 + the fast terms' share: rounding lsb^2 tau0 / 12,
// Gauss-Markov the larger of sigma^2 tau0 and 2 sigma^2 T, sinusoids A^2 tau0 / 2). Random walk:
// the fitted K (its interval in the note; its 95 % upper bound where K is not identified, or not
// in the model), the other slow terms named in the note with the covering value; with
// covering_walk the largest 3 AVAR_slow(tau) / tau over 1 s <= tau <= horizon (what a VIO filter
// with one random walk must assume for its bias model to cover the sensor over that horizon, at
// the cost of trusting the IMU less everywhere). Per sensor: the largest axis. Throws naming the
// sensor when no axis was analysed.
VioNoise vio_noise(const std::vector<ChannelReport>& reports, double rate_hz, const VioOptions& options = {});

// The unit of a term's parameter for a channel measured in `unit` (rad/s, m/s^2 or another).
std::string parameter_unit(allan::TermKind kind, std::size_t parameter, const std::string& unit);
// The reported model's white noise term, or null (no full fit, or no white term).
const allan::ParameterEstimate* model_white(const ChannelReport& report);

// The fit's terms from a --terms value: "all", or letters of Q N B K R (commas allowed).
// Throws std::invalid_argument naming an unknown letter.
allan::FitOptions fit_options_from_terms(const std::string& terms);

void print_table(const io::SeriesInfo& info, const std::vector<ChannelReport>& reports, std::FILE* table_out);
std::string json_report(const io::SeriesInfo& info, const std::vector<ChannelReport>& reports, const StillRuns& runs = {},
                        const VioOptions& vio = {});

}  // namespace vimu::host::analysis
