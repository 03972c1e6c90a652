#include "vimu/host/camera/landmarks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace vimu::host::camera {
namespace {

// vio_data_simulation's house_model/house.txt: a 10 x 10 m house, walls 6.5 m, a ridge at
// 10 m, a door and a window on the x = 0 wall (segment end points, x0 y0 z0 x1 y1 z1).
constexpr std::array<std::array<double, 6>, 23> kHouseSegments{{
    {0, 0, 0, 0, 0, 6.5},   {10, 0, 0, 10, 0, 6.5},  {10, 10, 0, 10, 10, 6.5}, {0, 10, 0, 0, 10, 6.5},
    {0, 0, 0, 10, 0, 0},    {10, 0, 0, 10, 10, 0},   {10, 10, 0, 0, 10, 0},    {0, 10, 0, 0, 0, 0},
    {0, 0, 6.5, 0, 5, 10},  {0, 5, 10, 0, 10, 6.5},  {10, 0, 6.5, 10, 5, 10},  {10, 5, 10, 10, 10, 6.5},
    {0, 5, 10, 10, 5, 10},  {0, 0, 6.5, 10, 0, 6.5}, {0, 10, 6.5, 10, 10, 6.5}, {0, 6, 0, 0, 8, 0},
    {0, 8, 0, 0, 8, 5},     {0, 8, 5, 0, 6, 5},      {0, 6, 5, 0, 6, 0},       {0, 2, 2.5, 0, 4, 2.5},
    {0, 4, 2.5, 0, 4, 5},   {0, 4, 5, 0, 2, 5},      {0, 2, 5, 0, 2, 2.5},
}};

std::uint32_t index_of(std::vector<Landmark>& points, const Eigen::Vector3d& p) {
  for (const Landmark& known : points) {
    if (known.position_m == p) return known.id;
  }
  const auto id = static_cast<std::uint32_t>(points.size());
  points.push_back({id, p, -1});
  return id;
}

}  // namespace

double PlanarPatch::ray_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d n = edge_a_m.cross(edge_b_m);
  const double along = n.dot(direction);
  if (std::fabs(along) < 1e-15 * n.norm() * direction.norm()) return -1;
  const double s = n.dot(origin_m - origin) / along;
  if (!(s > 0)) return -1;
  const Eigen::Vector3d q = origin + s * direction - origin_m;
  const double a = q.dot(edge_a_m) / edge_a_m.squaredNorm();
  const double b = q.dot(edge_b_m) / edge_b_m.squaredNorm();
  return a >= 0 && a <= 1 && b >= 0 && b <= 1 ? s : -1;
}

LandmarkWorld house_world() {
  LandmarkWorld world;
  for (const auto& s : kHouseSegments) {
    const std::uint32_t first = index_of(world.landmarks, {s[0], s[1], s[2]});
    const std::uint32_t second = index_of(world.landmarks, {s[3], s[4], s[5]});
    world.segments.push_back({first, second});
  }
  const std::size_t corners = world.landmarks.size();
  for (std::size_t i = 0; i < corners; ++i) {
    const auto id = static_cast<std::uint32_t>(world.landmarks.size());
    world.landmarks.push_back({id, world.landmarks[i].position_m + Eigen::Vector3d(0.5, 0.5, -0.5), -1});
  }
  return world;
}

LandmarkWorld generated_world(const Eigen::AlignedBox3d& extent, const GeneratedWorldOptions& o) {
  LandmarkWorld world;
  const Eigen::Vector3d low = extent.min() - Eigen::Vector3d(o.margin_m, o.margin_m, o.floor_below_m);
  const double height = std::max(o.wall_height_m, extent.max().z() - low.z() + 1.0);
  const Eigen::Vector3d size(extent.max().x() + o.margin_m - low.x(), extent.max().y() + o.margin_m - low.y(), height);
  const Eigen::Vector3d ex(size.x(), 0, 0), ey(0, size.y(), 0), ez(0, 0, size.z());
  // Every face's normal points into the box (edge_a x edge_b).
  world.patches = {
      {low, ex, ey, 1},                        // floor, facing up
      {low, ez, ex, 2},                        // y = low.y, facing +y
      {low + ey, ex, ez, 3},                   // y = high, facing -y
      {low, ey, ez, 4},                        // x = low.x, facing +x
      {low + ex, ez, ey, 5},                   // x = high, facing -x
  };
  const double diagonal = std::hypot(size.x(), size.y());
  world.texture_cell_m = o.texture_cell_m > 0 ? o.texture_cell_m : std::clamp(diagonal / 60, 0.2, 2.0);
  std::mt19937_64 random(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t p = 0; p < world.patches.size(); ++p) {
    const PlanarPatch& patch = world.patches[p];
    // Corners strictly inside the patch: i = 1 .. cells_a - 1 (a corner on an edge is shared).
    const auto cells_a = static_cast<std::int64_t>(std::floor(patch.edge_a_m.norm() / world.texture_cell_m));
    const auto cells_b = static_cast<std::int64_t>(std::floor(patch.edge_b_m.norm() / world.texture_cell_m));
    const double corners = static_cast<double>(std::max<std::int64_t>(cells_a - 1, 0) * std::max<std::int64_t>(cells_b - 1, 0));
    const double area = patch.edge_a_m.cross(patch.edge_b_m).norm();
    const double probability = corners > 0 ? std::min(1.0, area * o.points_per_m2 / corners) : 0.0;
    const Eigen::Vector3d step_a = patch.edge_a_m.normalized() * world.texture_cell_m;
    const Eigen::Vector3d step_b = patch.edge_b_m.normalized() * world.texture_cell_m;
    for (std::int64_t i = 1; i < cells_a; ++i) {
      for (std::int64_t j = 1; j < cells_b; ++j) {
        if (!(unit(random) < probability)) continue;
        const auto id = static_cast<std::uint32_t>(world.landmarks.size());
        world.landmarks.push_back({id, patch.origin_m + static_cast<double>(i) * step_a + static_cast<double>(j) * step_b,
                                   static_cast<std::int32_t>(p)});
      }
    }
  }
  return world;
}

}  // namespace vimu::host::camera
