// Camera models, landmark worlds and visibility, against closed forms and brute force.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include <gtest/gtest.h>

#include "vimu/host/camera/camera_model.hpp"
#include "vimu/host/camera/landmarks.hpp"
#include "vimu/host/camera/observations.hpp"
#include "vimu/host/camera/renderer.hpp"
#include "vimu/host/logging/mcap_writer.hpp"
#include "vimu/host/logging/ros2_messages.hpp"

namespace vimu {
namespace {

using host::camera::CameraModel;
using host::camera::Distortion;

CameraModel pinhole() {
  CameraModel m;
  m.width_px = 640;
  m.height_px = 480;
  m.fx_px = 400;
  m.fy_px = 410;
  m.cx_px = 320;
  m.cy_px = 240;
  EXPECT_EQ(host::camera::finish_model(m), "");
  return m;
}

TEST(CameraModel, PinholeIsFocalTimesRatioPlusCentre) {
  const CameraModel m = pinhole();
  const auto p = host::camera::project(m, {0.3, -0.2, 2.0});
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->pixel.x(), 400 * 0.15 + 320);
  EXPECT_DOUBLE_EQ(p->pixel.y(), 410 * -0.1 + 240);
  EXPECT_DOUBLE_EQ(p->depth_m, 2.0);
  EXPECT_FALSE(host::camera::project(m, {0.3, -0.2, -2.0}));
  EXPECT_FALSE(host::camera::project(m, {0.3, -0.2, 0.0}));
  EXPECT_FALSE(host::camera::project(m, {NAN, 0, 1}));
}

TEST(CameraModel, RadTanAndEquidistantMatchTheirFormulas) {
  CameraModel r = pinhole();
  r.distortion = Distortion::RadialTangential;
  r.coefficients = {-0.28, 0.07, 2e-4, -3e-5};
  ASSERT_EQ(host::camera::finish_model(r), "");
  const double x = 0.4, y = -0.3, r2 = x * x + y * y;
  const double radial = 1 - 0.28 * r2 + 0.07 * r2 * r2;
  const Eigen::Vector2d d = host::camera::distort(r, {x, y});
  EXPECT_NEAR(d.x(), x * radial + 2 * 2e-4 * x * y + -3e-5 * (r2 + 2 * x * x), 1e-15);
  EXPECT_NEAR(d.y(), y * radial + 2e-4 * (r2 + 2 * y * y) + 2 * -3e-5 * x * y, 1e-15);

  CameraModel e = pinhole();
  e.distortion = Distortion::Equidistant;
  e.coefficients = {0, 0, 0, 0};
  ASSERT_EQ(host::camera::finish_model(e), "");
  // Zero coefficients: the ideal fisheye, radius = atan(r) (the angle to the axis).
  const Eigen::Vector2d f = host::camera::distort(e, {x, y});
  EXPECT_NEAR(f.norm(), std::atan(std::sqrt(r2)), 1e-15);
  EXPECT_NEAR(f.x() / f.y(), x / y, 1e-12);
}

TEST(CameraModel, PointsWhereTheDistortionFoldsBackAreNotProjected) {
  CameraModel m = pinhole();
  m.distortion = Distortion::RadialTangential;
  m.coefficients = {-0.5, 0, 0, 0};
  ASSERT_EQ(host::camera::finish_model(m), "");
  // r (1 - 0.5 r^2) stops growing at r = sqrt(2/3).
  EXPECT_NEAR(m.max_valid_radius, std::sqrt(2.0 / 3.0), 2e-4);
  EXPECT_TRUE(host::camera::project(m, {0.8, 0, 1}));
  EXPECT_FALSE(host::camera::project(m, {1.2, 0, 1}));  // would land at r 0.336, inside the image
}

TEST(CameraModel, BadNumbersAreNamed) {
  CameraModel m = pinhole();
  m.fx_px = -1;
  EXPECT_NE(host::camera::finish_model(m).find("focal"), std::string::npos);
  m = pinhole();
  m.coefficients[1] = NAN;
  EXPECT_NE(host::camera::finish_model(m).find("finite"), std::string::npos);
  m = pinhole();
  m.body_to_camera.linear() *= 2;
  EXPECT_NE(host::camera::finish_model(m).find("rigid"), std::string::npos);
  m = pinhole();
  m.width_px = 0;
  EXPECT_NE(host::camera::finish_model(m).find("resolution"), std::string::npos);
}

TEST(CameraProfiles, CourseAndEuroc) {
  const auto course = host::camera::find_camera_profile("course");
  ASSERT_EQ(course.size(), 1U);
  EXPECT_EQ(course[0].width_px, 640U);
  EXPECT_EQ(course[0].fx_px, 460);
  // vio_data_simulation's R_bc: the camera's z (viewing) axis is the body's -x.
  EXPECT_TRUE(course[0].body_to_camera.linear().col(2).isApprox(Eigen::Vector3d(-1, 0, 0)));
  const auto euroc = host::camera::find_camera_profile("euroc");
  ASSERT_EQ(euroc.size(), 2U);
  EXPECT_EQ(euroc[1].name, "cam1");
  // The EuRoC stereo baseline is 11.0 cm.
  EXPECT_NEAR((euroc[1].body_to_camera.translation() - euroc[0].body_to_camera.translation()).norm(), 0.1101, 1e-3);
  EXPECT_TRUE(host::camera::find_camera_profile("nope").empty());
}

TEST(Landmarks, HouseHasTheCourseSimulatorsPointsAndSegments) {
  const host::camera::LandmarkWorld house = host::camera::house_world();
  EXPECT_EQ(house.segments.size(), 23U);
  // Distinct end points of house.txt, counted by hand: 8 box corners, 4 eave ends on x = 0 and
  // x = 10 ... brute force instead: every segment end must be a landmark, all distinct.
  std::set<std::tuple<double, double, double>> ends;
  for (const auto& s : house.segments) {
    for (const std::uint32_t i : {s.first, s.second}) {
      const Eigen::Vector3d& p = house.landmarks[i].position_m;
      ends.insert({p.x(), p.y(), p.z()});
    }
  }
  EXPECT_EQ(house.landmarks.size(), 2 * ends.size());
  EXPECT_EQ(house.landmarks[ends.size()].position_m, house.landmarks[0].position_m + Eigen::Vector3d(0.5, 0.5, -0.5));
  EXPECT_EQ(house.landmarks[0].position_m, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(house.landmarks[1].position_m, Eigen::Vector3d(0, 0, 6.5));
}

TEST(Observations, FacingAndOcclusionByBruteForce) {
  host::camera::LandmarkWorld world;
  // A wall at z = 5 facing the camera (-z), a point on it, a free point behind it, a point on
  // a second wall at z = 8 facing away.
  world.patches.push_back({{-1, -1, 5}, {0, 2, 0}, {2, 0, 0}, 0});
  world.patches.push_back({{-1, -1, 8}, {2, 0, 0}, {0, 2, 0}, 0});
  ASSERT_LT(world.patches[0].normal().z(), 0);
  ASSERT_GT(world.patches[1].normal().z(), 0);
  world.landmarks = {{0, {0.1, 0.1, 5}, 0}, {1, {0.2, 0.2, 7}, -1}, {2, {0.3, 0.1, 8}, 1}, {3, {3, 0, 7}, -1}};
  CameraModel m = pinhole();
  host::camera::VisibilityRules rules;
  auto ids = [&](const host::camera::VisibilityRules& r) {
    std::vector<std::uint32_t> out;
    for (const auto& o : host::camera::observe(m, world, Eigen::Isometry3d::Identity(), r)) out.push_back(o.landmark_id);
    return out;
  };
  EXPECT_EQ(ids(rules), (std::vector<std::uint32_t>{0, 3}));  // 1 hidden by the wall, 2 faces away (and hidden)
  rules.occlusion = false;
  EXPECT_EQ(ids(rules), (std::vector<std::uint32_t>{0, 1, 3}));
  rules.facing = false;
  EXPECT_EQ(ids(rules), (std::vector<std::uint32_t>{0, 1, 2, 3}));
  rules.max_depth_m = 6;
  EXPECT_EQ(ids(rules), (std::vector<std::uint32_t>{0}));
}

TEST(Undistort, InvertsBothDistortionModels) {
  for (const Distortion d : {Distortion::RadialTangential, Distortion::Equidistant}) {
    CameraModel m = pinhole();
    m.distortion = d;
    m.coefficients = d == Distortion::RadialTangential ? std::array<double, 4>{-0.28, 0.07, 2e-4, -3e-5}
                                                       : std::array<double, 4>{0.01, -0.02, 0.003, -0.001};
    ASSERT_EQ(host::camera::finish_model(m), "");
    for (double x = -1.0; x <= 1.0; x += 0.25) {
      for (double y = -0.75; y <= 0.75; y += 0.25) {
        const auto back = host::camera::undistort(m, host::camera::distort(m, {x, y}));
        ASSERT_TRUE(back) << x << " " << y;
        EXPECT_NEAR(back->x(), x, 1e-9);
        EXPECT_NEAR(back->y(), y, 1e-9);
      }
    }
  }
}

// CRC-32 (ISO-HDLC): the catalogue's check value, and slicing-by-8 against the bitwise definition.
TEST(Crc32, CheckValueAndEveryLengthAgainstTheBitwiseDefinition) {
  const std::string check = "123456789";
  EXPECT_EQ(host::logging::crc32({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}), 0xCBF43926U);
  std::vector<std::uint8_t> data(100);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 37 + 11);
  for (std::size_t n = 0; n <= data.size(); ++n) {
    std::uint32_t bitwise = 0xFFFFFFFFU;
    for (std::size_t i = 0; i < n; ++i) {
      bitwise ^= data[i];
      for (int b = 0; b < 8; ++b) bitwise = (bitwise & 1U) != 0 ? (bitwise >> 1U) ^ 0xEDB88320U : bitwise >> 1U;
    }
    ASSERT_EQ(host::logging::crc32({data.data(), n}), ~bitwise) << n;
  }
}

// XCDR1 little endian by hand: encapsulation 00 01 00 00, then sec, nanosec, the frame id with
// its NUL, padding to 8, the doubles.
TEST(Ros2Cdr, PoseStampedBytesByHand) {
  const auto bytes = host::logging::ros2::encode_pose_stamped({1'500'000'007, "w"}, {1, 2, 3}, Eigen::Quaterniond(1, 0, 0, 0));
  ASSERT_EQ(bytes.size(), 4U + 4 + 4 + 4 + 2 + 2 + 7 * 8);
  const std::vector<std::uint8_t> head = {0, 1, 0, 0, 1, 0, 0, 0, 7, 0x65, 0xCD, 0x1D, 2, 0, 0, 0, 'w', 0, 0, 0};
  EXPECT_TRUE(std::equal(head.begin(), head.end(), bytes.begin()));
  double x = 0, w = 0;
  std::memcpy(&x, bytes.data() + 20, 8);
  std::memcpy(&w, bytes.data() + 20 + 6 * 8, 8);
  EXPECT_EQ(x, 1.0);
  EXPECT_EQ(w, 1.0);
}

}  // namespace
}  // namespace vimu
