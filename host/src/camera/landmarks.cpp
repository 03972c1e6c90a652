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
    {0, 0, 0, 0, 0, 6.5},    {10, 0, 0, 10, 0, 6.5},   {10, 10, 0, 10, 10, 6.5}, {0, 10, 0, 0, 10, 6.5},  {0, 0, 0, 10, 0, 0},
    {10, 0, 0, 10, 10, 0},   {10, 10, 0, 0, 10, 0},    {0, 10, 0, 0, 0, 0},      {0, 0, 6.5, 0, 5, 10},   {0, 5, 10, 0, 10, 6.5},
    {10, 0, 6.5, 10, 5, 10}, {10, 5, 10, 10, 10, 6.5}, {0, 5, 10, 10, 5, 10},    {0, 0, 6.5, 10, 0, 6.5}, {0, 10, 6.5, 10, 10, 6.5},
    {0, 6, 0, 0, 8, 0},      {0, 8, 0, 0, 8, 5},       {0, 8, 5, 0, 6, 5},       {0, 6, 5, 0, 6, 0},      {0, 2, 2.5, 0, 4, 2.5},
    {0, 4, 2.5, 0, 4, 5},    {0, 4, 5, 0, 2, 5},       {0, 2, 5, 0, 2, 2.5},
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

double Lighting::brightness(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) const {
  double level = ambient;
  for (const PointLight& light : lights) {
    const Eigen::Vector3d to_light = light.position_m - point;
    const double distance2 = to_light.squaredNorm();
    const double facing = normal.dot(to_light);
    if (!(facing > 0)) continue;
    const double range2 = light.range_m * light.range_m;
    level += light.intensity * facing / std::sqrt(distance2) * range2 / (range2 + distance2);
  }
  return level;
}

void texture_patches(LandmarkWorld& world) {
  world.textures.clear();
  if (!(world.texture_cell_m > 0)) return;
  const Lighting& lighting = world.lighting;
  const bool lit = !lighting.lights.empty() || lighting.ambient != 1;
  for (std::size_t index = 0; index < world.patches.size(); ++index) {
    const PlanarPatch& p = world.patches[index];
    const Eigen::Vector3d step_a = p.edge_a_m.normalized() * world.texture_cell_m;
    const Eigen::Vector3d step_b = p.edge_b_m.normalized() * world.texture_cell_m;
    const Eigen::Vector3d normal = p.normal();
    SurfaceTexture::Detail detail;
    if (lit) {
      detail.brightness = [&lighting, &p, step_a, step_b, normal](double x, double y) {
        return lighting.brightness(p.origin_m + x * step_a + y * step_b, normal);
      };
    }
    for (const Landmark& l : world.landmarks) {  // the landmarks on cell corners of this patch: drawn clean
      if (l.patch != static_cast<std::int32_t>(index)) continue;
      const Eigen::Vector3d d = l.position_m - p.origin_m;
      const double i = d.dot(step_a) / step_a.squaredNorm(), j = d.dot(step_b) / step_b.squaredNorm();
      if (std::fabs(i - std::round(i)) < 1e-6 && std::fabs(j - std::round(j)) < 1e-6)
        detail.clear_corners.emplace_back(std::llround(i), std::llround(j));
    }
    world.textures.emplace_back(p.texture_seed, p.edge_a_m.norm() / world.texture_cell_m, p.edge_b_m.norm() / world.texture_cell_m, detail);
  }
}

namespace {

// Landmarks on a patch's inner cell corners where all four cells differ by kLandmarkContrast
// levels or more (a corner a front end finds and refines), each with the given density.
constexpr int kLandmarkContrast = 80;

void add_corner_landmarks(LandmarkWorld& world, std::size_t patch_index, double points_per_m2, std::mt19937_64& random) {
  const PlanarPatch& patch = world.patches[patch_index];
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Corners strictly inside the patch: i = 1 .. cells_a - 1 (a corner on an edge is shared).
  const auto cells_a = static_cast<std::int64_t>(std::floor(patch.edge_a_m.norm() / world.texture_cell_m));
  const auto cells_b = static_cast<std::int64_t>(std::floor(patch.edge_b_m.norm() / world.texture_cell_m));
  std::vector<std::pair<std::int64_t, std::int64_t>> strong;
  for (std::int64_t i = 1; i < cells_a; ++i) {
    for (std::int64_t j = 1; j < cells_b; ++j) {
      if (corner_contrast(patch.texture_seed, i, j) >= kLandmarkContrast) strong.emplace_back(i, j);
    }
  }
  const double area = patch.edge_a_m.cross(patch.edge_b_m).norm();
  const double probability = strong.empty() ? 0.0 : std::min(1.0, area * points_per_m2 / static_cast<double>(strong.size()));
  const Eigen::Vector3d step_a = patch.edge_a_m.normalized() * world.texture_cell_m;
  const Eigen::Vector3d step_b = patch.edge_b_m.normalized() * world.texture_cell_m;
  for (const auto& [i, j] : strong) {
    if (!(unit(random) < probability)) continue;
    const auto id = static_cast<std::uint32_t>(world.landmarks.size());
    world.landmarks.push_back(
        {id, patch.origin_m + static_cast<double>(i) * step_a + static_cast<double>(j) * step_b, static_cast<std::int32_t>(patch_index)});
  }
}

}  // namespace

LandmarkWorld room_world(const Eigen::AlignedBox3d& extent, const RoomOptions& o) {
  LandmarkWorld world;
  const double travel_m = std::max(o.max_speed_m_s, 0.0) * o.clearance_s;
  const double wall = std::max(o.wall_clearance_m, travel_m);
  const Eigen::Vector3d low = extent.min() - Eigen::Vector3d(wall, wall, std::max(o.floor_clearance_m, travel_m));
  const double top = extent.max().z() + std::max(o.ceiling_clearance_m, travel_m);
  const Eigen::Vector3d size(extent.max().x() + wall - low.x(), extent.max().y() + wall - low.y(), std::max(o.min_height_m, top - low.z()));
  const Eigen::Vector3d ex(size.x(), 0, 0), ey(0, size.y(), 0), ez(0, 0, size.z());
  // Every face's normal points into the room (edge_a x edge_b); each its own texture seed.
  const auto seed = static_cast<std::uint32_t>(o.seed * 8);
  world.patches = {
      {low, ex, ey, seed + 1},       // floor, facing up
      {low, ez, ex, seed + 2},       // y = low.y, facing +y
      {low + ey, ex, ez, seed + 3},  // y = high, facing -y
      {low, ey, ez, seed + 4},       // x = low.x, facing +x
      {low + ex, ez, ey, seed + 5},  // x = high, facing -x
      {low + ez, ey, ex, seed + 6},  // ceiling, facing down
  };
  const double diagonal = std::hypot(size.x(), size.y());
  world.texture_cell_m = o.texture_cell_m > 0 ? o.texture_cell_m : std::clamp(diagonal / 60, 0.2, 2.0);
  // A texture holds at most 4096 cells across (texture.hpp): a room kilometres wide gets larger cells.
  world.texture_cell_m = std::max(world.texture_cell_m, size.maxCoeff() / 4000);
  const Eigen::Vector3d centre = low + 0.5 * size;
  world.lighting.ambient = 0.4;
  for (const double height : {0.3, 0.7}) {
    world.lighting.lights.push_back({Eigen::Vector3d(centre.x(), centre.y(), low.z() + height * size.z()), 0.3, 0.5 * diagonal});
  }
  std::mt19937_64 random(o.seed);
  for (std::size_t p = 0; p < world.patches.size(); ++p) add_corner_landmarks(world, p, o.points_per_m2, random);
  texture_patches(world);
  return world;
}

}  // namespace vimu::host::camera
