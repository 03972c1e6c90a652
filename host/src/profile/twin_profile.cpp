#include "vimu/host/profile/twin_profile.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/core.h>

#include "vimu/host/analysis/parallel_for.hpp"
#include "vimu/host/daemon/status.hpp"
#include "vimu/host/profile/profile_model.hpp"
#include "vimu/protocol/error_terms.hpp"

namespace vimu::host::profile {
namespace {

using daemon::kChannelNames;

// The three axes' common LSB, or 0 (with a note) when they differ or one has none.
double common_lsb(const std::vector<analysis::ChannelReport>& reports, std::size_t first, std::string& note) {
  const double lsb = reports[first].channel.lsb;
  for (std::size_t c = first; c < first + 3; ++c) {
    if (!(reports[c].channel.lsb > 0) || std::fabs(reports[c].channel.lsb / lsb - 1) > 1e-9) {
      note = "the axes' resolutions differ or are not on a grid: none emulated";
      return 0;
    }
  }
  note = "the record's own LSB";
  return lsb;
}

constexpr double kRadiansToDegrees = 57.29577951308232;
constexpr double kStandardGravity_m_s2 = 9.80665;
constexpr double kHeadroom = 1.5;  // range over the record's largest value

// The record's largest |value| of the sensor (channels first..first+2), in deg/s or g.
double sensor_peak(const io::SeriesInfo& info, std::size_t first, double to_unit, std::size_t& channel) {
  double peak = 0;
  for (std::size_t c = first; c < first + 3; ++c) {
    if (info.peak_abs[c] * to_unit >= peak) {
      peak = info.peak_abs[c] * to_unit;
      channel = c;
    }
  }
  return peak;
}

// The given range (checked against the record) or the smallest of `ladder` holding the
// record's peak with headroom (beyond the ladder: the next whole number, up to `most`).
std::uint32_t choose_range(std::uint32_t given, double peak, const std::vector<std::uint32_t>& ladder, std::uint32_t most, const char* unit,
                           const std::string& channel, std::string& comment) {
  if (given != 0) {
    if (peak > given) {
      throw std::runtime_error(
          fmt::format("--full-scale: {} reaches {:.4g} {} in the record, beyond the given {} {}", channel, peak, unit, given, unit));
    }
    comment = "the part's range (--full-scale)";
    return given;
  }
  const double wanted = kHeadroom * peak;
  std::uint32_t range = 0;
  for (const std::uint32_t r : ladder) {
    if (r >= wanted) {
      range = r;
      break;
    }
  }
  if (range == 0) range = static_cast<std::uint32_t>(std::ceil(wanted));
  if (range > most) {
    throw std::runtime_error(
        fmt::format("--profile-out: {} reaches {:.4g} {}, beyond what a profile holds ({} {})", channel, peak, unit, most, unit));
  }
  comment = fmt::format(
      "the smallest common range holding 1.5 x the record's largest value ({:.4g} {}, {}); "
      "the part's: --full-scale",
      peak, unit, channel);
  return std::max<std::uint32_t>(range, 1);
}

void set_ranges(ProfileDescription& profile, const io::SeriesInfo& info, const TwinRanges& ranges) {
  if (info.peak_abs.size() != 6) throw std::runtime_error("--profile-out: the record's largest values are unknown");
  std::size_t gyro_channel = 0, accel_channel = 3;
  const double gyro_peak = sensor_peak(info, 0, kRadiansToDegrees, gyro_channel);
  const double accel_peak = sensor_peak(info, 3, 1 / kStandardGravity_m_s2, accel_channel);
  profile.gyro_full_scale_dps = choose_range(ranges.gyro_dps, gyro_peak, {125, 250, 500, 1000, 2000, 4000}, 65535, "deg/s",
                                             kChannelNames[gyro_channel], profile.gyro_full_scale_comment);
  profile.accel_full_scale_g =
      choose_range(ranges.accel_g, accel_peak, {2, 4, 8, 16, 32}, 255, "g", kChannelNames[accel_channel], profile.accel_full_scale_comment);
}

// A narrow band whose correlation time outlasts the record is, over the record, one line of
// fixed amplitude: as a process a twin would draw a new (Rayleigh) amplitude each time, a
// scatter the record does not have. Such terms become sinusoids of the same power
// (A = sigma sqrt(2), the phase drawn), and the model is refitted so that the amplitudes'
// intervals are their own. Returns what was changed, or "".
std::string lines_as_sinusoids(allan::ModelFit& fit, const std::vector<allan::TauEstimate>& taus, double tau0_s,
                               const allan::ModelFitOptions& options, double record_s) {
  using allan::TermKind;
  allan::Model model = fit.model;
  std::string changed;
  for (allan::Term& term : model.terms) {
    if (term.kind != TermKind::Oscillation || term.value[2] < record_s) continue;
    changed += fmt::format("{}the {:.4g} Hz band (correlation time {:.3g} s, beyond the record's {:.4g} s)", changed.empty() ? "" : ", ",
                           term.value[1], term.value[2], record_s);
    term = {TermKind::Sinusoid, {term.value[0] * std::sqrt(2.0), term.value[1], 0}};
  }
  if (changed.empty()) return "";
  allan::ModelFit refit = allan::fit_structure(taus, tau0_s, model, options);
  if (!refit.valid) throw std::runtime_error("--profile-out: the refit with lines as sinusoids failed");
  fit = std::move(refit);
  return fmt::format(
      "{}: refitted as a sinusoid (amplitude sigma sqrt(2), phase drawn): {:.0f} % of taus inside, "
      "fit / measured {:.3f}-{:.3f}",
      changed, 100 * fit.goodness.within_fraction(), fit.goodness.ratio_min, fit.goodness.ratio_max);
}

struct TwinFit {
  allan::ModelFit fit;
  std::string lines;  // narrow bands written as sinusoids
};

// One channel's fit with the terms the firmware emulates.
TwinFit twin_fit(const analysis::ChannelReport& report, const io::SeriesInfo& info) {
  allan::ModelFitOptions options;
  options.finite_state_only = true;
  options.rounding_lsb = report.channel.lsb;
  options.max_gauss_markov = 4;
  // The sinusoid slots beyond the fit's are for narrow bands that turn out to be lines.
  static_assert(protocol::kMaxSinusoids >= 2 + protocol::kMaxOscillations);
  options.max_sinusoids = 2;
  options.max_oscillations = static_cast<unsigned>(protocol::kMaxOscillations);
  options.model_error_floor = 0.003;  // a twin must follow the short taus to their own precision
  TwinFit out;
  out.fit = allan::fit_model(report.fit.taus, 1.0 / info.rate_hz, options);
  if (!out.fit.valid) throw std::runtime_error("--profile-out: " + report.channel.name + ": too few taus to fit a model");
  out.lines = lines_as_sinusoids(out.fit, report.fit.taus, 1.0 / info.rate_hz, options, static_cast<double>(info.samples) / info.rate_hz);
  return out;
}

}  // namespace

TwinProfile twin_profile(const std::string& source, const io::SeriesInfo& info, const std::vector<analysis::ChannelReport>& reports,
                         const TwinRanges& ranges) {
  if (reports.size() != 6) throw std::runtime_error("--profile-out needs the six channels of an IMU record (EuRoC or candump)");
  for (std::size_t c = 0; c < 6; ++c) {
    if (reports[c].channel.name != kChannelNames[c]) throw std::runtime_error("--profile-out needs the six channels of an IMU record");
    if (!reports[c].channel.not_analysed.empty() || reports[c].fit.taus.empty()) {
      throw std::runtime_error("--profile-out: " + reports[c].channel.name + " was not analysed (" + reports[c].channel.not_analysed + ")");
    }
  }
  const double rate = std::round(info.rate_hz);
  if (std::fabs(info.rate_hz / rate - 1) > 1e-3 || rate < 1 || rate > 10000) {
    throw std::runtime_error(
        fmt::format("--profile-out: the record's rate {:.6g} Hz is not a whole number of Hz in 1..10000", info.rate_hz));
  }
  TwinProfile twin;
  ProfileDescription& profile = twin.profile;
  profile.name = "twin of " + std::filesystem::path(source).filename().string();
  profile.description = fmt::format("noise fitted by vimu allan from {} ({} samples at {:.6g} Hz)", source, info.samples, info.rate_hz);
  profile.rate_hz = static_cast<std::uint32_t>(rate);
  set_ranges(profile, info, ranges);
  profile.header = {"A vimu device profile: the noise of a real record, fitted (vimu allan --profile-out), for",
                    "vimu emulate / synth / calibrate --profile-file. The ranges are the part's (--full-scale) or the",
                    "smallest holding the record; gravity is not in a noise record: edit it to the world's. Each",
                    "value has its unit and 95 % interval beside it; a narrow band that outlasts the record is a",
                    "sinusoid (a line of drawn phase); a term an axis does not list is not in its fitted model",
                    "(emulated as off). Per channel, the fit with the terms the firmware emulates:"};
  // The six fits are independent: one per core.
  std::vector<TwinFit> fits(6);
  analysis::parallel_for(6, [&](std::size_t c) { fits[c] = twin_fit(reports[c], info); });
  for (std::size_t c = 0; c < 6; ++c) {
    const allan::ModelFit& fit = fits[c].fit;
    const std::string& lines = fits[c].lines;
    ProfileSensor& sensor = c < 3 ? profile.gyro : profile.accel;
    sensor.axes[c % 3] = profile_axis(fit);
    const auto& g = fit.goodness;
    const std::string verdict = fmt::format(
        "  {}: {} ({}): {:.0f} % of {} taus inside the measured intervals or 5 %, fit / measured {:.3f}-{:.3f}", kChannelNames[c],
        g.fits ? "fits" : "DOES NOT FIT", fit.structure, 100 * g.within_fraction(), g.taus, g.ratio_min, g.ratio_max);
    profile.header.push_back(verdict);
    if (!lines.empty()) profile.header.push_back("    " + lines);
    twin.verdicts.push_back(verdict);
  }
  profile.gyro.output_lsb = common_lsb(reports, 0, profile.gyro.output_lsb_comment);
  profile.accel.output_lsb = common_lsb(reports, 3, profile.accel.output_lsb_comment);
  return twin;
}

}  // namespace vimu::host::profile
