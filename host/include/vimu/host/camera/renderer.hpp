#pragma once
// Renders what a camera sees of a landmark world's planar patches as an 8-bit grayscale
// image. Each patch carries a checkerboard of cells whose grey levels vary from cell to cell
// (dark cells 20..100, light 150..235, from the patch's seed), so every cell corner is a
// strong, unambiguous corner; landmarks on patches lie on cell corners (generated_world).
// One ray per pixel centre through the distortion; each pixel is the texture's exact average
// over the pixel's footprint (a box in texture space from the neighbouring rays), which
// anti-aliases without supersampling. Motion blur averages renders over the exposure; noise
// is Gaussian per pixel. Back faces are drawn flat dark; where no patch is hit, the sky is a
// flat 128.
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/camera/camera_model.hpp"
#include "vimu/host/camera/landmarks.hpp"

namespace vimu::host::camera {

struct RenderOptions {
  double noise_sigma_levels = 0;  // Gaussian noise per pixel, grey levels
  double gain = 1;                // brightness factor around mid-grey (an exposure setting)
};

// Normalized undistorted coordinates of a distorted normalized point (the inverse of distort),
// or nothing where the distortion is not one-to-one.
std::optional<Eigen::Vector2d> undistort(const CameraModel& model, const Eigen::Vector2d& distorted);

class ImageRenderer {
 public:
  ImageRenderer(const CameraModel& camera, const LandmarkWorld& world, double cell_m, const RenderOptions& options);
  std::uint32_t width() const { return camera_.width_px; }
  std::uint32_t height() const { return camera_.height_px; }
  // world_to_camera: T_CW at each instant of the exposure (one pose: no blur). Row-major pixels.
  void render(std::span<const Eigen::Isometry3d> world_to_camera, std::span<std::uint8_t> image, std::mt19937_64& random);

 private:
  void trace(const Eigen::Isometry3d& world_to_camera);
  void shade(std::span<float> sum) const;
  CameraModel camera_;
  const LandmarkWorld& world_;
  double cell_m_;
  RenderOptions options_;
  Eigen::Matrix3Xf rays_;             // per pixel, camera frame (z = 1); NaN where no ray
  std::vector<std::int8_t> patch_;    // per pixel: patch hit, -1 sky, -2 a back face
  std::vector<float> tex_x_, tex_y_;  // per pixel: texture coordinates in cells
  std::vector<std::int32_t> cell_;    // per pixel: the cell hit, i and j interleaved
  std::vector<float> accumulated_;
};

// The grey level of cell (i, j) of a patch whose texture seed is `seed`.
std::uint8_t cell_level(std::uint32_t seed, std::int64_t i, std::int64_t j);

}  // namespace vimu::host::camera
