#pragma once
// The world a camera sees: landmark points (with ids), line segments between them, and
// textured planar rectangles that carry points, hide what lies behind them and are what the
// renderer draws, lit by point lights.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/camera/texture.hpp"

namespace vimu::host::camera {

// A rectangle origin + a * edge_a + b * edge_b, a and b in [0, 1]; its front faces along normal
// (edge_a x edge_b, normalized).
struct PlanarPatch {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d edge_a_m = Eigen::Vector3d::UnitX();
  Eigen::Vector3d edge_b_m = Eigen::Vector3d::UnitY();
  std::uint32_t texture_seed = 0;  // the renderer's pattern on this patch
  Eigen::Vector3d normal() const { return edge_a_m.cross(edge_b_m).normalized(); }
  // Where the ray origin + s * direction meets the patch (s > 0), or a negative number.
  double ray_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
};

struct Landmark {
  std::uint32_t id = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  // The patch the point lies on (seen only from its front), or -1 for a free point.
  std::int32_t patch = -1;
};

struct Segment {
  std::uint32_t first = 0, second = 0;  // indices into the landmarks
};

// A light at a point: a surface facing it at distance d gets intensity * cos(angle) *
// range^2 / (range^2 + d^2) (Lambert's law with a falloff that stays finite near the light).
struct PointLight {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double intensity = 1;
  double range_m = 10;
};

// How bright a surface point is: ambient plus the lights, a factor on the texture's level.
// No lights and ambient 1: every surface at its texture's own level.
struct Lighting {
  double ambient = 1;
  std::vector<PointLight> lights;
  double brightness(const Eigen::Vector3d& point_m, const Eigen::Vector3d& normal) const;
};

struct LandmarkWorld {
  std::vector<Landmark> landmarks;
  std::vector<Segment> segments;
  std::vector<PlanarPatch> patches;
  double texture_cell_m = 0;             // the patches' mosaic cell (texture.hpp); 0: nothing to render
  std::vector<SurfaceTexture> textures;  // one per patch (texture_patches), what the renderer draws
  Lighting lighting;
};

// Builds every patch's texture from its seed and the world's cell (sizes in cells from its edges).
// Cost: a few ns per texel (up to 4096 x 4096 texels per patch), 5 bytes each.
void texture_patches(LandmarkWorld& world);

// vio_data_simulation's house: its 23 segments, their distinct end points in order of first
// appearance, then each point moved by (0.5, 0.5, -0.5), as its CreatePointsLines makes them.
// Free points: no patches.
LandmarkWorld house_world();

// A room around a trajectory, so that a camera looking any way sees a surface: a floor, four
// walls and a ceiling, facing in. Each surface stands off the box of the positions by its
// clearance, or by clearance_s of travel at the trajectory's top speed where that is more (at 20
// frames/s a surface a second away moves by 1/20 of its distance per frame: trackable). The room
// is at least min_height_m high. The surfaces carry the textures of texture.hpp, each with its own
// seed, and two lights at the room's centre (at 30 % and 70 % of its height) with an ambient part,
// so brightness varies across and between surfaces. The landmarks are cell corners of the
// mosaic where all four cells differ strongly (a corner a front end finds), each taken with the
// probability that gives points_per_m2 (all strong corners where they are fewer), from the seed.
// The cell is texture_cell_m, or with 0 the room's horizontal diagonal / 60 (within 0.2 .. 2 m,
// and at least 1/4000 of its longest side: a texture holds 4096 cells across).
struct RoomOptions {
  double wall_clearance_m = 3.0;
  double floor_clearance_m = 1.5;
  double ceiling_clearance_m = 3.0;
  double clearance_s = 1.0;
  double max_speed_m_s = 0;
  double min_height_m = 6.0;
  double points_per_m2 = 1.0;
  double texture_cell_m = 0;
  std::uint64_t seed = 1;
};
LandmarkWorld room_world(const Eigen::AlignedBox3d& trajectory_extent, const RoomOptions& options);

}  // namespace vimu::host::camera
