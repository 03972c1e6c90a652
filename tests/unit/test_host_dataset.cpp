// vimu::host_dataset alone (this program links only it): a EuRoC dataset's imu0 written by the
// dataset writer reads back through the one EuRoC imu0 reader with the same values (to its 12
// significant digits), in the folder layout EuRoC's readers expect, and its sensor.yaml carries
// the noise under the keys Kalibr's IMU config reader takes (gyroscope_noise_density ...) beside
// EuRoC's rate_hz.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>

#include "vimu/host/dataset/euroc_dataset.hpp"
#include "vimu/host/trajectory/dataset_files.hpp"

#include "temp_dir.hpp"

namespace {

namespace dataset = vimu::host::dataset;

// EuRoC's columns carry 12 significant digits.
double digits12(double value) { return 5e-12 * std::fabs(value); }

TEST(HostDataset, Imu0ReadsBackThroughTheEurocReader) {
  vimu::test::TempDir dir("vimu-host-dataset");
  dataset::NoiseTruth noise;
  noise.gyro_noise_density = 1.7e-4;
  noise.gyro_random_walk = 2.0e-5;
  noise.accel_noise_density = 2.0e-3;
  noise.accel_random_walk = 3.0e-3;
  dataset::EurocDatasetWriter writer(dir.path.string(), 200, noise, "a test", 9.81);
  for (int k = 0; k < 40; ++k) {
    const double t = k / 200.0;
    writer.imu(1'403'636'579'758'555'392LL + k * 5'000'000LL, {0.1 * std::sin(t), -0.25, 1e-7 * k}, {0.3, std::cos(t), 9.80665});
  }
  writer.close();
  const std::string csv = (dir.path / "mav0" / "imu0" / "data.csv").string();
  const auto rows = vimu::host::trajectory::read_euroc_imu(csv);
  ASSERT_EQ(rows.size(), 40U);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double t = static_cast<double>(k) / 200.0;
    EXPECT_EQ(rows[k].time_ns, 1'403'636'579'758'555'392LL + static_cast<std::int64_t>(k) * 5'000'000LL);
    EXPECT_NEAR(rows[k].gyro_rad_s.x(), 0.1 * std::sin(t), digits12(0.1 * std::sin(t)));
    EXPECT_NEAR(rows[k].gyro_rad_s.z(), 1e-7 * static_cast<double>(k), digits12(1e-7 * static_cast<double>(k)));
    EXPECT_NEAR(rows[k].accel_m_s2.y(), std::cos(t), digits12(std::cos(t)));
    EXPECT_DOUBLE_EQ(rows[k].accel_m_s2.z(), 9.80665);
  }
  EXPECT_TRUE(std::filesystem::exists(dir.path / "mav0" / "state_groundtruth_estimate0" / "data.csv"));
  const YAML::Node yaml = YAML::LoadFile((dir.path / "mav0" / "imu0" / "sensor.yaml").string());
  EXPECT_DOUBLE_EQ(yaml["gyroscope_noise_density"].as<double>(), 1.7e-4);
  EXPECT_DOUBLE_EQ(yaml["gyroscope_random_walk"].as<double>(), 2.0e-5);
  EXPECT_DOUBLE_EQ(yaml["accelerometer_noise_density"].as<double>(), 2.0e-3);
  EXPECT_DOUBLE_EQ(yaml["accelerometer_random_walk"].as<double>(), 3.0e-3);
  EXPECT_DOUBLE_EQ(yaml["rate_hz"].as<double>(), 200);
}

}  // namespace
