#include "vimu/host/camera/observations.hpp"

namespace vimu::host::camera {

std::vector<Observation> observe(const CameraModel& camera, const LandmarkWorld& world, const Eigen::Isometry3d& world_to_camera,
                                 const VisibilityRules& rules) {
  std::vector<Observation> seen;
  const Eigen::Vector3d centre_w = world_to_camera.inverse().translation();
  for (const Landmark& landmark : world.landmarks) {
    const std::optional<Projection> p = project(camera, world_to_camera * landmark.position_m);
    if (!p || p->depth_m < rules.min_depth_m || p->depth_m > rules.max_depth_m) continue;
    if (rules.field_of_view && !in_image(camera, p->pixel)) continue;
    const Eigen::Vector3d to_camera = centre_w - landmark.position_m;
    if (rules.facing && landmark.patch >= 0 && !(to_camera.dot(world.patches[static_cast<std::size_t>(landmark.patch)].normal()) > 0)) {
      continue;
    }
    if (rules.occlusion) {
      bool hidden = false;
      for (std::size_t j = 0; j < world.patches.size() && !hidden; ++j) {
        if (static_cast<std::int32_t>(j) == landmark.patch) continue;
        const double s = world.patches[j].ray_hit(centre_w, -to_camera);  // s = 1 at the landmark
        hidden = s > 1e-9 && s < 1 - 1e-9;
      }
      if (hidden) continue;
    }
    seen.push_back({landmark.id, p->pixel, p->normalized, p->depth_m});
  }
  return seen;
}

void add_pixel_noise(std::vector<Observation>& observations, double sigma_px, std::mt19937_64& random) {
  if (!(sigma_px > 0)) return;
  std::normal_distribution<double> noise(0.0, sigma_px);
  for (Observation& o : observations) {
    const double du = noise(random);
    const double dv = noise(random);
    o.pixel += Eigen::Vector2d(du, dv);
  }
}

}  // namespace vimu::host::camera
