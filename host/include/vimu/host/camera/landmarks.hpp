#pragma once
// The world a camera sees: landmark points (with ids), line segments between them, and
// textured planar rectangles that carry points, hide what lies behind them and are what the
// renderer draws.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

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

struct LandmarkWorld {
  std::vector<Landmark> landmarks;
  std::vector<Segment> segments;
  std::vector<PlanarPatch> patches;
  double texture_cell_m = 0;  // the patches' checkerboard cell (renderer.hpp); 0: nothing to render
};

// vio_data_simulation's house: its 23 segments, their distinct end points in order of first
// appearance, then each point moved by (0.5, 0.5, -0.5), as its CreatePointsLines makes them.
// Free points: no patches.
LandmarkWorld house_world();

// Walls and a floor around a trajectory: the box of its positions grown by margin_m
// horizontally, the floor floor_below_m under its lowest point and the walls wall_height_m
// high. Their inner faces carry the renderer's checkerboard; the landmarks are cell corners
// (where four cells meet: a corner a front end finds), each taken with the probability that
// gives points_per_m2, from the seed. The cell is texture_cell_m, or with 0 the box's
// horizontal diagonal / 60 (within 0.2 .. 2 m: a wall across the box spans ~10 px per cell).
struct GeneratedWorldOptions {
  double margin_m = 3.0;
  double floor_below_m = 1.5;
  double wall_height_m = 6.0;
  double points_per_m2 = 1.0;
  double texture_cell_m = 0;
  std::uint64_t seed = 1;
};
LandmarkWorld generated_world(const Eigen::AlignedBox3d& trajectory_extent, const GeneratedWorldOptions& options);

}  // namespace vimu::host::camera
