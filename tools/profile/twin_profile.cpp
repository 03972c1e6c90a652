#include "profile/twin_profile.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/core.h>

#include "profile/profile_file.hpp"
#include "profile/profile_model.hpp"
#include "vimu/host/daemon/status.hpp"

namespace vimu::tools {
namespace {

using host::daemon::kChannelNames;

// The three axes' common LSB, or 0 (with a note) when they differ or one has none.
double common_lsb(const std::vector<ChannelReport>& reports, std::size_t first, std::string& note) {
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

}  // namespace

void write_twin_profile(const std::string& path, const std::string& source, const SeriesInfo& info,
                        const std::vector<ChannelReport>& reports, std::FILE* table_out) {
  if (reports.size() != 6) throw std::runtime_error("--profile-out needs the six channels of an IMU record (EuRoC or candump)");
  for (std::size_t c = 0; c < 6; ++c) {
    if (reports[c].channel.name != kChannelNames[c]) throw std::runtime_error("--profile-out needs the six channels of an IMU record");
    if (!reports[c].channel.not_analysed.empty() || reports[c].fit.taus.empty()) {
      throw std::runtime_error("--profile-out: " + reports[c].channel.name + " was not analysed (" + reports[c].channel.not_analysed + ")");
    }
  }
  const double rate = std::round(info.rate_hz);
  if (std::fabs(info.rate_hz / rate - 1) > 1e-3 || rate < 1 || rate > 10000) {
    throw std::runtime_error(fmt::format("--profile-out: the record's rate {:.6g} Hz is not a whole number of Hz in 1..10000", info.rate_hz));
  }
  ProfileDescription profile;
  profile.name = "twin of " + std::filesystem::path(source).filename().string();
  profile.description = fmt::format("noise fitted by vimu allan from {} ({} samples at {:.6g} Hz)", source, info.samples, info.rate_hz);
  profile.rate_hz = static_cast<std::uint32_t>(rate);
  profile.header = {
      "A vimu device profile: the noise of a real record, fitted (vimu allan --profile-out), for",
      "vimu emulate / synth / calibrate --profile-file. Ranges and gravity are not in a noise record:",
      "edit them to the device's. Each value has its unit and 95 % interval beside it; a term an axis",
      "does not list is not in its fitted model (emulated as off). Per channel, the fit with the terms",
      "the firmware emulates:"};
  for (std::size_t c = 0; c < 6; ++c) {
    host::allan::ModelFitOptions options;
    options.finite_state_only = true;
    options.rounding_lsb = reports[c].channel.lsb;
    options.max_gauss_markov = 4;
    options.max_sinusoids = static_cast<unsigned>(firmware::kMaxSinusoids);
    options.max_oscillations = static_cast<unsigned>(firmware::kMaxOscillations);
    options.model_error_floor = 0.003;  // a twin must follow the short taus to their own precision
    const host::allan::ModelFit fit = host::allan::fit_model(reports[c].fit.taus, 1.0 / info.rate_hz, options);
    if (!fit.valid) throw std::runtime_error("--profile-out: " + reports[c].channel.name + ": too few taus to fit a model");
    ProfileSensor& sensor = c < 3 ? profile.gyro : profile.accel;
    sensor.axes[c % 3] = profile_axis(fit);
    const auto& g = fit.goodness;
    const std::string verdict = fmt::format("  {}: {} ({}): {:.0f} % of {} taus inside the measured intervals or 5 %, fit / measured {:.3f}-{:.3f}",
                                            kChannelNames[c], g.fits ? "fits" : "DOES NOT FIT", fit.structure,
                                            100 * g.within_fraction(), g.taus, g.ratio_min, g.ratio_max);
    profile.header.push_back(verdict);
    if (table_out != nullptr) fmt::print(table_out, "profile{}\n", verdict.substr(1));
  }
  profile.gyro.output_lsb = common_lsb(reports, 0, profile.gyro.output_lsb_comment);
  profile.accel.output_lsb = common_lsb(reports, 3, profile.accel.output_lsb_comment);
  write_profile_file(path, profile);
  if (table_out != nullptr) fmt::print(table_out, "wrote the device profile {}\n", path);
}

}  // namespace vimu::tools
