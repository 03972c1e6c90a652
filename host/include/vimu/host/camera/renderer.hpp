#pragma once
// Renders what a camera sees of a landmark world's planar patches as an 8-bit grayscale
// image. Each patch carries its texture (texture.hpp: a mosaic whose strong cell corners are the
// landmarks, finer octaves down to the texel, lighting baked in). One ray per pixel centre
// through the distortion; each pixel is the texture's exact average over the pixel's footprint
// (a box in texture space from the neighbouring rays; for an oblique view, whose box would be
// over 3 times the footprint, split along its longer side into up to 4 boxes), which
// anti-aliases without supersampling. Motion blur averages renders over
// the exposure; noise is Gaussian per pixel. Back faces are drawn flat dark; where no patch is
// hit, the sky is a flat 128.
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
  // The world must have its textures (texture_patches); throws std::invalid_argument otherwise.
  ImageRenderer(const CameraModel& camera, const LandmarkWorld& world, const RenderOptions& options);
  std::uint32_t width() const { return camera_.width_px; }
  std::uint32_t height() const { return camera_.height_px; }
  // world_to_camera: T_CW at each instant of the exposure (one pose: no blur). Row-major pixels.
  void render(std::span<const Eigen::Isometry3d> world_to_camera, std::span<std::uint8_t> image, std::mt19937_64& random);
  // The share of the last render's pixels (its last pose) that saw no surface, 0 .. 1.
  double sky_share() const { return sky_share_; }

 private:
  static constexpr std::size_t kTilePx = 16;
  void trace(const Eigen::Isometry3d& world_to_camera);
  // Per patch, the convex outline (normalized image coordinates) of the rays that can hit it.
  std::vector<std::vector<Eigen::Vector2d>> patch_outlines(const Eigen::Isometry3d& world_to_camera) const;
  static bool overlaps(const std::vector<Eigen::Vector2d>& outline, const Eigen::AlignedBox2f& tile);
  void shade(std::span<float> sum) const;
  float surface_level(std::size_t u, std::size_t v) const;  // a pixel on a patch's front
  CameraModel camera_;
  const LandmarkWorld& world_;
  RenderOptions options_;
  Eigen::Matrix3Xf rays_;  // per pixel, camera frame (z = 1); NaN where no ray
  std::size_t tiles_across_ = 0;
  std::vector<Eigen::AlignedBox2f> tile_bounds_;  // per kTilePx x kTilePx tile: its rays' box
  std::vector<std::int8_t> patch_;                // per pixel: patch hit, -1 sky, -2 a back face
  std::vector<float> tex_x_, tex_y_;              // per pixel: texture coordinates in cells
  std::vector<float> accumulated_;
  double sky_share_ = 0;
};

// An image a visual front end cannot use: over half of it sees no surface, or its grey levels'
// standard deviation is under 4 (one flat level, up to noise).
bool nearly_blank(std::span<const std::uint8_t> image, double sky_share);

}  // namespace vimu::host::camera
