// vimu::host_profile alone (this program links only it): a profile file written by hand reads
// as the values in it, its text reads back the same, each refusal names the file and key, and
// the Allan view of an axis holds the terms the file lists.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "vimu/host/profile/profile_file.hpp"
#include "vimu/host/profile/profile_model.hpp"
#include "vimu/protocol/error_terms.hpp"

#include "temp_dir.hpp"

namespace {

namespace profile = vimu::host::profile;
namespace fs = std::filesystem;

struct TempDir : vimu::test::TempDir {
  TempDir() : vimu::test::TempDir("vimu-host-profile") {}
};

const char* const kHandWritten = R"(vimu_profile: 1
name: bench part
rate_hz: 400
gyro_full_scale_dps: 500
accel_full_scale_g: 8
gravity_m_s2: 9.80665
gyro:
  output_lsb: 1.0e-4
  all:
    white_noise_density: 2.5e-4
    bias_random_walk: 3.0e-6
    gauss_markov: [{sigma: 1.0e-4, time_s: 120}]
    sinusoids: [{amplitude: 2.0e-3, frequency_hz: 37.5}]
accel:
  x: {white_noise_density: 1.0e-3, output_filter_samples: 2, bias_offset: -0.02}
  y: {white_noise_density: 1.1e-3}
  z: {white_noise_density: 1.2e-3, oscillations: [{sigma: 5.0e-3, frequency_hz: 80, time_s: 2}]}
)";

std::string refusal(const std::string& path) {
  try {
    profile::load_profile_file(path);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

TEST(HostProfile, AHandWrittenFileReadsAsWritten) {
  TempDir dir;
  const profile::ProfileDescription p = profile::load_profile_file(dir.file("part.yaml", kHandWritten));
  EXPECT_EQ(p.name, "bench part");
  EXPECT_EQ(p.rate_hz, 400U);
  EXPECT_EQ(p.gyro_full_scale_dps, 500U);
  EXPECT_EQ(p.accel_full_scale_g, 8U);
  EXPECT_DOUBLE_EQ(p.gravity_m_s2, 9.80665);
  EXPECT_DOUBLE_EQ(p.gyro.output_lsb, 1.0e-4);
  for (const profile::ProfileAxis& axis : p.gyro.axes) {  // "all": the same on every axis
    EXPECT_DOUBLE_EQ(axis.value(vimu::protocol::AxisTerm::WhiteNoise), 2.5e-4);
    EXPECT_DOUBLE_EQ(axis.value(vimu::protocol::AxisTerm::BiasRandomWalk), 3.0e-6);
    ASSERT_EQ(axis.gauss_markov.size(), 1U);
    EXPECT_DOUBLE_EQ(axis.gauss_markov[0].time_s, 120);
    ASSERT_EQ(axis.sinusoids.size(), 1U);
    EXPECT_DOUBLE_EQ(axis.sinusoids[0].frequency_hz, 37.5);
  }
  EXPECT_EQ(p.accel.axes[0].output_filter_samples, 2U);
  EXPECT_DOUBLE_EQ(p.accel.axes[0].value(vimu::protocol::AxisTerm::BiasOffset), -0.02);
  EXPECT_DOUBLE_EQ(p.accel.axes[1].value(vimu::protocol::AxisTerm::WhiteNoise), 1.1e-3);
  ASSERT_EQ(p.accel.axes[2].oscillations.size(), 1U);
  EXPECT_DOUBLE_EQ(p.accel.axes[2].oscillations[0].frequency_hz, 80);
}

TEST(HostProfile, ItsTextReadsBackTheSameValues) {
  TempDir dir;
  const profile::ProfileDescription p = profile::load_profile_file(dir.file("part.yaml", kHandWritten));
  const profile::ProfileDescription q = profile::load_profile_file(dir.file("again.yaml", profile::profile_text(p)));
  EXPECT_EQ(q.rate_hz, p.rate_hz);
  EXPECT_DOUBLE_EQ(q.gyro.output_lsb, p.gyro.output_lsb);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(q.gyro.axes[i].value(vimu::protocol::AxisTerm::WhiteNoise),
                     p.gyro.axes[i].value(vimu::protocol::AxisTerm::WhiteNoise));
    EXPECT_DOUBLE_EQ(q.accel.axes[i].value(vimu::protocol::AxisTerm::WhiteNoise),
                     p.accel.axes[i].value(vimu::protocol::AxisTerm::WhiteNoise));
    EXPECT_EQ(q.accel.axes[i].oscillations.size(), p.accel.axes[i].oscillations.size());
    EXPECT_EQ(q.gyro.axes[i].sinusoids.size(), 1U);
  }
  EXPECT_DOUBLE_EQ(q.accel.axes[0].value(vimu::protocol::AxisTerm::BiasOffset), -0.02);
}

TEST(HostProfile, EachRefusalNamesTheFileAndKey) {
  TempDir dir;
  std::string text = kHandWritten;
  const std::string unknown = dir.file("unknown.yaml", text + "colour: blue\n");
  EXPECT_EQ(refusal(unknown).rfind(unknown + ": colour: unknown key", 0), 0U) << refusal(unknown);
  const std::string negative = dir.file("negative.yaml", std::string(kHandWritten).replace(text.find("2.5e-4"), 6, "-2.5e-4"));
  EXPECT_NE(refusal(negative).find("gyro.all.white_noise_density: -0.00025 is negative"), std::string::npos) << refusal(negative);
  std::string many = "vimu_profile: 1\nrate_hz: 200\ngyro: {all: {gauss_markov: [";
  for (std::size_t i = 0; i <= vimu::protocol::kMaxGaussMarkovTerms; ++i) many += (i ? ", " : "") + std::string("{sigma: 1, time_s: 1}");
  many += "]}}\naccel: {all: {}}\n";
  const std::string too_many = dir.file("many.yaml", many);
  EXPECT_NE(refusal(too_many).find("gyro.all.gauss_markov: 7 terms; the firmware has 6 per axis"), std::string::npos) << refusal(too_many);
  EXPECT_EQ(refusal((dir.path / "missing.yaml").string()), "cannot open " + (dir.path / "missing.yaml").string());
}

TEST(HostProfile, TheAllanViewHoldsTheListedTerms) {
  TempDir dir;
  const profile::ProfileDescription p = profile::load_profile_file(dir.file("part.yaml", kHandWritten));
  const vimu::host::allan::Model gyro = profile::allan_model(p.gyro.axes[0], p.gyro.output_lsb);
  // white, random walk, one Gauss-Markov, one sinusoid and the output's rounding
  ASSERT_EQ(gyro.terms.size(), 5U);
  EXPECT_EQ(gyro.terms.back().kind, vimu::host::allan::TermKind::Rounding);
  EXPECT_DOUBLE_EQ(gyro.terms.back().value[0], 1.0e-4);
  const vimu::host::allan::Model accel_z = profile::allan_model(p.accel.axes[2], 0);
  ASSERT_EQ(accel_z.terms.size(), 2U);
  EXPECT_EQ(accel_z.terms[1].kind, vimu::host::allan::TermKind::Oscillation);
  EXPECT_DOUBLE_EQ(accel_z.terms[1].value[2], 2);
  EXPECT_EQ(profile::allan_model(p.accel.axes[0], 0).filter_samples, 2U);
}

TEST(HostProfile, TheSecondOrderNonlinearityReadsAndWritesWithItsUnit) {
  TempDir dir;
  const std::string text = std::string(kHandWritten)
                               .replace(std::string(kHandWritten).find("  y: {white_noise_density: 1.1e-3}"), 34,
                                        "  y: {white_noise_density: 1.1e-3, second_order_nonlinearity: -3.0e-4}");
  const profile::ProfileDescription p = profile::load_profile_file(dir.file("part.yaml", text));
  EXPECT_DOUBLE_EQ(p.accel.axes[1].value(vimu::protocol::AxisTerm::SecondOrderNonlinearity), -3.0e-4);  // either sign
  EXPECT_DOUBLE_EQ(p.accel.axes[0].value(vimu::protocol::AxisTerm::SecondOrderNonlinearity), 0);
  const std::string written = profile::profile_text(p);
  const std::size_t at = written.find("second_order_nonlinearity: -0.0003");
  ASSERT_NE(at, std::string::npos) << written;
  EXPECT_EQ(written.substr(at, written.find('\n', at) - at), "second_order_nonlinearity: -0.0003  # 1/(m/s^2)");
  EXPECT_EQ(written.find("second_order_nonlinearity", at + 1), std::string::npos);  // only where it is set
  const profile::ProfileDescription q = profile::load_profile_file(dir.file("again.yaml", written));
  EXPECT_DOUBLE_EQ(q.accel.axes[1].value(vimu::protocol::AxisTerm::SecondOrderNonlinearity), -3.0e-4);
  EXPECT_EQ(profile::allan_model(q.accel.axes[1], 0).terms.size(), 1U);  // not a noise term: white noise only
}

}  // namespace
