// Surface textures, the room around a trajectory and the renderer's shading, against brute force.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "vimu/host/camera/camera_model.hpp"
#include "vimu/host/camera/landmarks.hpp"
#include "vimu/host/camera/renderer.hpp"
#include "vimu/host/camera/texture.hpp"

namespace vimu {
namespace {

using host::camera::SurfaceTexture;

// The mean level over [x0, x1] x [y0, y1] (cells) by summing every texel's overlap.
double brute_force_average(const SurfaceTexture& t, double x0, double x1, double y0, double y1) {
  const double s = t.texels_per_cell();
  x0 = std::clamp(x0 * s, 0.0, static_cast<double>(t.width()));
  x1 = std::clamp(x1 * s, 0.0, static_cast<double>(t.width()));
  y0 = std::clamp(y0 * s, 0.0, static_cast<double>(t.height()));
  y1 = std::clamp(y1 * s, 0.0, static_cast<double>(t.height()));
  double sum = 0;
  for (auto j = static_cast<std::int64_t>(std::floor(y0)); static_cast<double>(j) < y1; ++j) {
    const double wy = std::min(y1, static_cast<double>(j + 1)) - std::max(y0, static_cast<double>(j));
    for (auto i = static_cast<std::int64_t>(std::floor(x0)); static_cast<double>(i) < x1; ++i) {
      const double wx = std::min(x1, static_cast<double>(i + 1)) - std::max(x0, static_cast<double>(i));
      sum += wx * wy * t.texel(i, j);
    }
  }
  return sum / ((x1 - x0) * (y1 - y0));
}

TEST(Texture, BoxAveragesEqualTheTexelSums) {
  const SurfaceTexture texture(11, 7.5, 5.25);
  EXPECT_EQ(texture.texels_per_cell(), 16);
  EXPECT_EQ(texture.width(), 120);
  EXPECT_EQ(texture.height(), 84);
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> at(-0.5, 8.0), size(0.001, 1.5);
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    const double x0 = at(random), y0 = at(random) * 0.7, w = size(random) * (k % 3 == 0 ? 0.05 : 1), h = size(random);
    if (std::min(x0 + w, 7.5) - std::max(x0, 0.0) < 0.01 || std::min(y0 + h, 5.25) - std::max(y0, 0.0) < 0.01) continue;
    worst = std::max(worst, std::fabs(texture.box_average(x0, x0 + w, y0, y0 + h) - brute_force_average(texture, x0, x0 + w, y0, y0 + h)));
  }
  EXPECT_LT(worst, 1e-3);
}

// Corners and edges at every scale: along a row, the level changes at most boundaries of every
// octave's cells (1, 1/2, ... 1/16 of a cell), not only at the mosaic's.
TEST(Texture, EveryOctaveHasItsOwnEdges) {
  const SurfaceTexture texture(5, 20, 20);
  const std::int64_t t = texture.texels_per_cell();
  for (std::int64_t size = t; size >= 1; size /= 2) {
    int boundaries = 0, changes = 0;
    for (std::int64_t j = 3; j < texture.height(); j += 37) {
      for (std::int64_t i = size; i < texture.width(); i += size) {
        if (size < t && i % (2 * size) == 0) continue;  // a coarser octave's boundary
        ++boundaries;
        changes += texture.texel(i, j) != texture.texel(i - 1, j) ? 1 : 0;
      }
    }
    EXPECT_GT(changes, 0.8 * boundaries) << "cells of " << size << " texels";
  }
  // The mosaic under the detail has no period: a cell's level says nothing of its neighbours'
  // (the correlation of neighbours along a row is near 0, not -1 as on a checkerboard).
  double sum = 0, sum2 = 0, cross = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double a = host::camera::cell_level(5, k, 7), b = host::camera::cell_level(5, k + 1, 7);
    sum += a;
    sum2 += a * a;
    cross += a * b;
  }
  const double mean = sum / n, variance = sum2 / n - mean * mean;
  EXPECT_NEAR((cross / n - mean * mean) / variance, 0.0, 0.05);
  // Another seed, another surface.
  const SurfaceTexture other(6, 20, 20);
  int same = 0;
  for (std::int64_t i = 0; i < 1000; ++i) same += texture.texel(i * 7 % 640, i * 13 % 640) == other.texel(i * 7 % 640, i * 13 % 640);
  EXPECT_LT(same, 100);
}

TEST(Texture, LightingIsBakedIntoTheTexels) {
  const SurfaceTexture unlit(9, 4, 3);
  SurfaceTexture::Detail detail;
  detail.brightness = [](double x, double y) { return 0.4 + 0.1 * x + 0.05 * y; };
  const SurfaceTexture lit(9, 4, 3, detail);
  for (std::int64_t j = 0; j < lit.height(); j += 5) {
    for (std::int64_t i = 0; i < lit.width(); i += 3) {
      const double b = 0.4 + 0.1 * (static_cast<double>(i) + 0.5) / 16 + 0.05 * (static_cast<double>(j) + 0.5) / 16;
      if (unlit.texel(i, j) == 0 || unlit.texel(i, j) == 255) continue;  // clipped before lighting
      ASSERT_NEAR(lit.texel(i, j), unlit.texel(i, j) * b, 0.5 + 0.5 * b) << i << " " << j;
    }
  }
  EXPECT_THROW(SurfaceTexture(1, 0, 3), std::invalid_argument);
  EXPECT_THROW(SurfaceTexture(1, 5000, 3), std::invalid_argument);
  EXPECT_EQ(SurfaceTexture(1, 1000, 3).texels_per_cell(), 4);  // 4096 texels across at most
  EXPECT_EQ(SurfaceTexture(1, 3000, 3).texels_per_cell(), 1);
}

// A cleared corner is four flat quadrants (the mosaic's cells) for half a cell around it;
// elsewhere the finer octaves draw inside those quadrants too.
TEST(Texture, ClearedCornersAreFourFlatQuadrants) {
  SurfaceTexture::Detail detail;
  detail.clear_corners = {{3, 4}};
  const SurfaceTexture texture(21, 10, 10, detail), plain(21, 10, 10);
  const std::int64_t half = texture.texels_per_cell() / 2;
  auto flat_quadrants = [&](const SurfaceTexture& t, std::int64_t ci, std::int64_t cj) {
    const std::int64_t i0 = ci * 2 * half - half, j0 = cj * 2 * half - half;
    for (std::int64_t j = j0; j < j0 + 2 * half; ++j) {
      for (std::int64_t i = i0; i < i0 + 2 * half; ++i) {
        const std::int64_t qi = i < ci * 2 * half ? i0 : i0 + half, qj = j < cj * 2 * half ? j0 : j0 + half;
        if (t.texel(i, j) != t.texel(qi, qj)) return false;
      }
    }
    return true;
  };
  EXPECT_TRUE(flat_quadrants(texture, 3, 4));
  EXPECT_FALSE(flat_quadrants(plain, 3, 4));
  EXPECT_FALSE(flat_quadrants(texture, 5, 4));
  // The quadrants are the mosaic's cells, as corner_contrast measures them.
  const std::int64_t c = 3 * 2 * half, r = 4 * 2 * half;
  EXPECT_EQ(texture.texel(c - 1, r - 1), host::camera::cell_level(21, 2, 3));
  EXPECT_EQ(texture.texel(c, r), host::camera::cell_level(21, 3, 4));
  const int a = texture.texel(c - 1, r - 1), b = texture.texel(c, r - 1), d = texture.texel(c - 1, r), e = texture.texel(c, r);
  EXPECT_EQ(std::min({std::abs(a - b), std::abs(d - e), std::abs(a - d), std::abs(b - e)}), host::camera::corner_contrast(21, 3, 4));
}

TEST(Room, SurroundsTheTrajectoryInEveryDirection) {
  const Eigen::AlignedBox3d extent(Eigen::Vector3d(-2, -1, 0), Eigen::Vector3d(4, 3, 2));
  for (const double speed : {0.0, 5.0}) {
    host::camera::RoomOptions options;
    options.max_speed_m_s = speed;
    const auto world = host::camera::room_world(extent, options);
    ASSERT_EQ(world.patches.size(), 6U);
    ASSERT_EQ(world.textures.size(), 6U);
    const double wall = std::max(3.0, speed), floor = std::max(1.5, speed), ceiling = std::max(3.0, speed);
    std::mt19937_64 random(2);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> normal;
    double nearest = 1e9;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d origin = extent.min() + extent.sizes().cwiseProduct(Eigen::Vector3d(unit(random), unit(random), unit(random)));
      const Eigen::Vector3d direction = Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized();
      double hit = 1e9;
      for (const auto& patch : world.patches) {
        const double s = patch.ray_hit(origin, direction);
        if (s > 0 && (origin - patch.origin_m).dot(patch.normal()) > 0) hit = std::min(hit, s);
      }
      ASSERT_LT(hit, 1e8) << "a ray from inside the box escapes the room";
      nearest = std::min(nearest, hit);
    }
    EXPECT_GE(nearest, std::min({wall, floor, ceiling}) - 1e-9);
    const Eigen::Vector3d low = extent.min() - Eigen::Vector3d(wall, wall, floor);
    EXPECT_NEAR(world.patches[0].origin_m.z(), low.z(), 1e-12);
    EXPECT_NEAR(world.patches[5].origin_m.z(), std::max(extent.max().z() + ceiling, low.z() + 6), 1e-12);
    // The landmarks: about one per m^2 of each face, or all its strong corners where it has fewer.
    double expected = 0;
    for (const auto& p : world.patches) {
      const auto cells_a = static_cast<std::int64_t>(p.edge_a_m.norm() / world.texture_cell_m);
      const auto cells_b = static_cast<std::int64_t>(p.edge_b_m.norm() / world.texture_cell_m);
      int strong = 0;
      for (std::int64_t i = 1; i < cells_a; ++i) {
        for (std::int64_t j = 1; j < cells_b; ++j) strong += host::camera::corner_contrast(p.texture_seed, i, j) >= 80 ? 1 : 0;
      }
      expected += std::min<double>(strong, p.edge_a_m.cross(p.edge_b_m).norm());
    }
    EXPECT_NEAR(static_cast<double>(world.landmarks.size()), expected, 4 * std::sqrt(expected));
    for (const auto& l : world.landmarks) {
      const auto& p = world.patches[static_cast<std::size_t>(l.patch)];
      const double i = (l.position_m - p.origin_m).dot(p.edge_a_m.normalized()) / world.texture_cell_m;
      const double j = (l.position_m - p.origin_m).dot(p.edge_b_m.normalized()) / world.texture_cell_m;
      ASSERT_NEAR(i, std::round(i), 1e-9);
      ASSERT_NEAR(j, std::round(j), 1e-9);
      ASSERT_GE(host::camera::corner_contrast(p.texture_seed, std::llround(i), std::llround(j)), 80);
    }
  }
}

// From anywhere inside the room, looking any way, every pixel sees a surface: none is sky (a
// patch that the per-tile culling dropped wrongly would leave sky), for a pinhole and a fisheye.
TEST(Renderer, InsideTheRoomNoPixelIsSky) {
  const auto world = host::camera::room_world(Eigen::AlignedBox3d(Eigen::Vector3d(-5, -4, 0), Eigen::Vector3d(5, 4, 2)), {});
  for (const auto distortion : {host::camera::Distortion::None, host::camera::Distortion::Equidistant}) {
    host::camera::CameraModel m;
    m.width_px = 320;
    m.height_px = 240;
    m.fx_px = m.fy_px = distortion == host::camera::Distortion::None ? 200 : 150;  // the fisheye: up to 76 deg off axis
    m.cx_px = 159.5;
    m.cy_px = 119.5;
    m.distortion = distortion;
    ASSERT_EQ(host::camera::finish_model(m), "");
    host::camera::ImageRenderer renderer(m, world, {});
    std::vector<std::uint8_t> image(320 * 240);
    std::mt19937_64 random(8);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; k < 60; ++k) {
      Eigen::Isometry3d world_camera = Eigen::Isometry3d::Identity();
      world_camera.linear() = Eigen::Quaterniond(unit(random) - 0.5, unit(random) - 0.5, unit(random) - 0.5, unit(random) - 0.5)
                                  .normalized()
                                  .toRotationMatrix();
      world_camera.translation() = Eigen::Vector3d(-5 + 10 * unit(random), -4 + 8 * unit(random), 2 * unit(random));
      const Eigen::Isometry3d pose = world_camera.inverse();
      renderer.render({&pose, 1}, image, random);
      ASSERT_EQ(renderer.sky_share(), 0.0) << "pose " << k;
    }
  }
}

// A room kilometres long gets cells large enough for its textures (at most 4096 cells across).
TEST(Room, AKilometresLongRoomHasItsTextures) {
  const auto world = host::camera::room_world(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(12000, 1, 1)), {});
  EXPECT_NEAR(world.texture_cell_m, 12006.0 / 4000, 1e-9);
  ASSERT_EQ(world.textures.size(), 6U);
  EXPECT_LE(world.textures[0].width(), SurfaceTexture::kMaxTexelsPerSide);
}

// A wall straight ahead, square to the camera, at 40, 10 and 3.7 px per cell (2.5, 0.63 and
// 0.23 px per texel: a pixel in one texel, in a few, in many): every pixel is the exact mean of
// the texture over its footprint, the square of 10 m / f around its ray.
TEST(Renderer, EveryPixelIsItsFootprintsExactMean) {
  host::camera::LandmarkWorld world;
  world.patches.push_back({{-100, -100, 10}, {0, 200, 0}, {200, 0, 0}, 7});  // faces -z, towards the camera
  world.texture_cell_m = 1.0;
  host::camera::texture_patches(world);
  for (const double focal_px : {400.0, 100.0, 37.0}) {
    host::camera::CameraModel m;
    m.width_px = 640;
    m.height_px = 480;
    m.fx_px = m.fy_px = focal_px;
    m.cx_px = 320;
    m.cy_px = 240;
    ASSERT_EQ(host::camera::finish_model(m), "");
    host::camera::ImageRenderer renderer(m, world, {});
    std::vector<std::uint8_t> image(640 * 480);
    std::mt19937_64 random(1);
    const Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    renderer.render({&pose, 1}, image, random);
    // Pixel (u, v) sees world (x, y) = ((u - 320), (v - 240)) * 10 / f m: texture coordinates
    // y + 100 along edge_a, x + 100 along edge_b.
    const double metres_per_px = 10 / focal_px, half = 0.5 * metres_per_px;
    double worst = 0;
    for (std::uint32_t v = 0; v < 480; ++v) {
      for (std::uint32_t u = 0; u < 640; ++u) {
        const double a = (v - 240.0) * metres_per_px + 100, b = (u - 320.0) * metres_per_px + 100;
        const double expected = brute_force_average(world.textures[0], a - half, a + half, b - half, b + half);
        worst = std::max(worst, std::fabs(image[v * 640 + u] - expected));
      }
    }
    // The 8-bit rounding, and the renderer's single-precision texture coordinates (1e-7 of the
    // patch's 200 m: a box moved by 1e-4 texel shifts a mean over 4 texels by ~0.01 level).
    EXPECT_LE(worst, 0.5 + 0.03) << "f = " << focal_px << " px";
  }
  host::camera::CameraModel m;
  m.width_px = m.height_px = 10;
  m.fx_px = m.fy_px = 10;
  ASSERT_EQ(host::camera::finish_model(m), "");
  EXPECT_THROW(host::camera::ImageRenderer(m, host::camera::LandmarkWorld{}, {}), std::invalid_argument);
}

TEST(Renderer, NearlyBlankImagesAreTold) {
  std::vector<std::uint8_t> image(640 * 480, 128);
  EXPECT_TRUE(host::camera::nearly_blank(image, 0.0));  // one flat grey
  std::mt19937_64 random(4);
  for (auto& level : image) level = static_cast<std::uint8_t>(128 + static_cast<int>(random() % 7) - 3);
  EXPECT_TRUE(host::camera::nearly_blank(image, 0.0));  // flat up to noise (sd 2)
  for (std::size_t i = 0; i < image.size(); ++i) image[i] = static_cast<std::uint8_t>((i / 16 + i / 640 / 16) % 2 != 0 ? 200 : 50);
  EXPECT_FALSE(host::camera::nearly_blank(image, 0.0));
  EXPECT_FALSE(host::camera::nearly_blank(image, 0.5));
  EXPECT_TRUE(host::camera::nearly_blank(image, 0.51));  // over half sky
}

}  // namespace
}  // namespace vimu
