#pragma once
// What a camera sees of a landmark world at one pose: each landmark in the field of view, in
// front of the camera within a depth range, facing the camera (points on a patch) and not
// hidden behind a patch; its pixel (optionally with Gaussian pixel noise) and normalized
// coordinates and its depth.
#include <cstdint>
#include <random>
#include <vector>

#include "vimu/host/camera/camera_model.hpp"
#include "vimu/host/camera/landmarks.hpp"

namespace vimu::host::camera {

struct VisibilityRules {
  double min_depth_m = 0.1;
  double max_depth_m = 100.0;
  bool field_of_view = true;  // pixel inside the image
  bool facing = true;         // points on a patch only from its front
  bool occlusion = true;      // hidden behind another patch
};

struct Observation {
  std::uint32_t landmark_id = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();       // with pixel noise when asked
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();  // undistorted, noise-free
  double depth_m = 0;
};

// world_to_camera: T_CW (p_C = T_CW p_W). Observations in landmark order.
std::vector<Observation> observe(const CameraModel& camera, const LandmarkWorld& world, const Eigen::Isometry3d& world_to_camera,
                                 const VisibilityRules& rules);

// Adds N(0, sigma^2) to both pixel coordinates of every observation.
void add_pixel_noise(std::vector<Observation>& observations, double sigma_px, std::mt19937_64& random);

}  // namespace vimu::host::camera
