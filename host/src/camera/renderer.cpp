#include "vimu/host/camera/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vimu::host::camera {
namespace {

constexpr float kSkyLevel = 128.0F;
constexpr float kBackFaceLevel = 40.0F;
constexpr std::int8_t kSky = -1, kBackFace = -2;

}  // namespace

std::optional<Eigen::Vector2d> undistort(const CameraModel& m, const Eigen::Vector2d& distorted) {
  if (m.distortion == Distortion::None) return distorted;
  // Newton on distort(x) = distorted with a central-difference Jacobian, from x = distorted.
  Eigen::Vector2d x = distorted;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const Eigen::Vector2d residual = distort(m, x) - distorted;
    if (residual.norm() < 1e-12) break;
    constexpr double h = 1e-7;
    Eigen::Matrix2d jacobian;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d step = Eigen::Vector2d::Zero();
      step[k] = h;
      jacobian.col(k) = (distort(m, x + step) - distort(m, x - step)) / (2 * h);
    }
    if (!(std::fabs(jacobian.determinant()) > 1e-12)) return std::nullopt;
    x -= jacobian.partialPivLu().solve(residual);
    if (!x.allFinite()) return std::nullopt;
  }
  const double range = m.distortion == Distortion::Equidistant ? std::atan(x.norm()) : x.norm();
  if (!(range <= m.max_valid_radius) || (distort(m, x) - distorted).norm() > 1e-9) return std::nullopt;
  return x;
}

ImageRenderer::ImageRenderer(const CameraModel& camera, const LandmarkWorld& world, const RenderOptions& options)
    : camera_(camera), world_(world), options_(options) {
  if (world.textures.size() != world.patches.size() || !(world.texture_cell_m > 0)) {
    throw std::invalid_argument("ImageRenderer: the world's patches have no textures (texture_patches)");
  }
  const std::size_t pixels = static_cast<std::size_t>(camera.width_px) * camera.height_px;
  rays_.resize(3, static_cast<Eigen::Index>(pixels));
  for (std::uint32_t v = 0; v < camera.height_px; ++v) {
    for (std::uint32_t u = 0; u < camera.width_px; ++u) {
      const Eigen::Vector2d d((u - camera.cx_px) / camera.fx_px, (v - camera.cy_px) / camera.fy_px);
      const std::optional<Eigen::Vector2d> n = undistort(camera, d);
      const auto column = static_cast<Eigen::Index>(static_cast<std::size_t>(v) * camera.width_px + u);
      rays_.col(column) = n ? Eigen::Vector3f(static_cast<float>(n->x()), static_cast<float>(n->y()), 1.0F)
                            : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    }
  }
  // Each tile's rays' box (normalized coordinates); a tile without rays keeps an empty box.
  tiles_across_ = (camera.width_px + kTilePx - 1) / kTilePx;
  tile_bounds_.assign(tiles_across_ * ((camera.height_px + kTilePx - 1) / kTilePx), Eigen::AlignedBox2f());
  for (std::uint32_t v = 0; v < camera.height_px; ++v) {
    for (std::uint32_t u = 0; u < camera.width_px; ++u) {
      const Eigen::Vector3f ray = rays_.col(static_cast<Eigen::Index>(static_cast<std::size_t>(v) * camera.width_px + u));
      if (!std::isnan(ray.x())) tile_bounds_[(v / kTilePx) * tiles_across_ + u / kTilePx].extend(ray.head<2>());
    }
  }
  patch_.resize(pixels);
  tex_x_.resize(pixels);
  tex_y_.resize(pixels);
  accumulated_.resize(pixels);
}

void ImageRenderer::trace(const Eigen::Isometry3d& world_to_camera) {
  const Eigen::Matrix3d r_cw = world_to_camera.linear();
  const Eigen::Vector3d centre = world_to_camera.inverse().translation();
  struct PatchInCamera {
    Eigen::Vector3f normal, edge_a, edge_b;
    float plane_offset, a_offset, b_offset, a_scale, b_scale, a_cells, b_cells;
  };
  std::vector<PatchInCamera> patches;
  for (const PlanarPatch& p : world_.patches) {
    const Eigen::Vector3d n = p.edge_a_m.cross(p.edge_b_m);
    const Eigen::Vector3d to_centre = centre - p.origin_m;
    patches.push_back({(r_cw * n).cast<float>(), (r_cw * p.edge_a_m).cast<float>(), (r_cw * p.edge_b_m).cast<float>(),
                       static_cast<float>(n.dot(-to_centre)), static_cast<float>(to_centre.dot(p.edge_a_m)),
                       static_cast<float>(to_centre.dot(p.edge_b_m)), static_cast<float>(1 / p.edge_a_m.squaredNorm()),
                       static_cast<float>(1 / p.edge_b_m.squaredNorm()), static_cast<float>(p.edge_a_m.norm() / world_.texture_cell_m),
                       static_cast<float>(p.edge_b_m.norm() / world_.texture_cell_m)});
  }
  // Each tile's rays are tested against the patches whose image can reach the tile only.
  const std::vector<std::vector<Eigen::Vector2d>> outlines = patch_outlines(world_to_camera);
  const std::size_t w = camera_.width_px, h = camera_.height_px;
  std::vector<std::size_t> candidates;
  std::size_t sky = 0;
  for (std::size_t tile = 0; tile < tile_bounds_.size(); ++tile) {
    candidates.clear();
    for (std::size_t p = 0; p < outlines.size(); ++p) {
      if (overlaps(outlines[p], tile_bounds_[tile])) candidates.push_back(p);
    }
    const std::size_t u0 = (tile % tiles_across_) * kTilePx, v0 = (tile / tiles_across_) * kTilePx;
    for (std::size_t v = v0; v < std::min(v0 + kTilePx, h); ++v) {
      for (std::size_t u = u0; u < std::min(u0 + kTilePx, w); ++u) {
        const std::size_t i = v * w + u;
        const Eigen::Vector3f d = rays_.col(static_cast<Eigen::Index>(i));
        std::int8_t hit = kSky;
        float best = std::numeric_limits<float>::infinity(), tx = 0, ty = 0;
        for (const std::size_t p : candidates) {
          const PatchInCamera& q = patches[p];
          const float along = q.normal.dot(d);
          if (along == 0) continue;
          const float s = q.plane_offset / along;
          if (!(s > 0) || s >= best) continue;
          const float a = (s * q.edge_a.dot(d) + q.a_offset) * q.a_scale;
          const float b = (s * q.edge_b.dot(d) + q.b_offset) * q.b_scale;
          if (a < 0 || a > 1 || b < 0 || b > 1) continue;
          best = s;
          hit = along < 0 ? static_cast<std::int8_t>(p) : kBackFace;
          tx = a * q.a_cells;
          ty = b * q.b_cells;
        }
        patch_[i] = hit;
        tex_x_[i] = tx;
        tex_y_[i] = ty;
        sky += hit == kSky ? 1 : 0;
      }
    }
  }
  sky_share_ = static_cast<double>(sky) / static_cast<double>(std::max<std::size_t>(w * h, 1));
}

std::vector<std::vector<Eigen::Vector2d>> ImageRenderer::patch_outlines(const Eigen::Isometry3d& world_to_camera) const {
  // A patch's part in front of the camera (its rectangle clipped to z >= kNear) projects onto the
  // convex polygon of its clipped corners' projections: every ray that can hit it lies inside.
  constexpr double kNear = 1e-6;
  std::vector<std::vector<Eigen::Vector2d>> outlines;
  for (const PlanarPatch& p : world_.patches) {
    const std::array<Eigen::Vector3d, 4> corners = {world_to_camera * p.origin_m, world_to_camera * (p.origin_m + p.edge_a_m),
                                                    world_to_camera * (p.origin_m + p.edge_a_m + p.edge_b_m),
                                                    world_to_camera * (p.origin_m + p.edge_b_m)};
    std::vector<Eigen::Vector2d> outline;
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector3d& a = corners[k];
      const Eigen::Vector3d& b = corners[(k + 1) % 4];
      if (a.z() >= kNear) outline.emplace_back(a.x() / a.z(), a.y() / a.z());
      if ((a.z() >= kNear) != (b.z() >= kNear)) {  // the edge crosses z = kNear: add the crossing
        const Eigen::Vector3d c = a + (kNear - a.z()) / (b.z() - a.z()) * (b - a);
        outline.emplace_back(c.x() / kNear, c.y() / kNear);
      }
    }
    outlines.push_back(std::move(outline));
  }
  return outlines;
}

bool ImageRenderer::overlaps(const std::vector<Eigen::Vector2d>& outline, const Eigen::AlignedBox2f& tile) {
  if (outline.size() < 3 || tile.isEmpty()) return false;
  // Separating axes of a convex polygon and a box: the box's axes, then each polygon edge (the
  // tile is apart when all its corners lie beyond one edge). A margin of 1e-4 covers the rays'
  // single precision.
  constexpr double kMargin = 1e-4;
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& q : outline) box.extend(q);
  const Eigen::AlignedBox2d t(tile.min().cast<double>() - Eigen::Vector2d::Constant(kMargin),
                              tile.max().cast<double>() + Eigen::Vector2d::Constant(kMargin));
  if (!box.intersects(t)) return false;
  double area2 = 0;
  for (std::size_t k = 0; k < outline.size(); ++k) {
    const Eigen::Vector2d& a = outline[k];
    const Eigen::Vector2d& b = outline[(k + 1) % outline.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  const double sign = area2 >= 0 ? 1.0 : -1.0;  // inside is left of each edge for a positive area
  for (std::size_t k = 0; k < outline.size(); ++k) {
    const Eigen::Vector2d& a = outline[k];
    const Eigen::Vector2d edge = outline[(k + 1) % outline.size()] - a;
    bool all_outside = true;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector2d corner = t.corner(static_cast<Eigen::AlignedBox2d::CornerType>(c)) - a;
      if (sign * (edge.x() * corner.y() - edge.y() * corner.x()) >= -kMargin * edge.norm()) all_outside = false;
    }
    if (all_outside) return false;
  }
  return true;
}

float ImageRenderer::surface_level(std::size_t u, std::size_t v) const {
  const std::size_t w = camera_.width_px, h = camera_.height_px, i = v * w + u;
  double x_u = 0, x_v = 0, y_u = 0, y_v = 0;
  const std::int8_t patch = patch_[i];
  if (u > 0 && u + 1 < w && v > 0 && v + 1 < h && patch_[i - 1] == patch && patch_[i + 1] == patch && patch_[i - w] == patch &&
      patch_[i + w] == patch) {
    // Inside the patch (most pixels): central differences.
    x_u = 0.5 * (static_cast<double>(tex_x_[i + 1]) - tex_x_[i - 1]);
    y_u = 0.5 * (static_cast<double>(tex_y_[i + 1]) - tex_y_[i - 1]);
    x_v = 0.5 * (static_cast<double>(tex_x_[i + w]) - tex_x_[i - w]);
    y_v = 0.5 * (static_cast<double>(tex_y_[i + w]) - tex_y_[i - w]);
  } else {
    // The texture-space derivative towards a neighbour on the same patch (central where both are).
    auto derivative = [&](const std::vector<float>& t, bool has_before, std::size_t before, bool has_after, std::size_t after) {
      const bool b = has_before && patch_[before] == patch, a = has_after && patch_[after] == patch;
      if (a && b) return 0.5 * (static_cast<double>(t[after]) - t[before]);
      if (a) return static_cast<double>(t[after]) - t[i];
      if (b) return static_cast<double>(t[i]) - t[before];
      return 0.0;
    };
    const bool left = u > 0, right = u + 1 < w, up = v > 0, down = v + 1 < h;
    x_u = derivative(tex_x_, left, i - 1, right, i + 1);
    x_v = derivative(tex_x_, up, i - w, down, i + w);
    y_u = derivative(tex_y_, left, i - 1, right, i + 1);
    y_v = derivative(tex_y_, up, i - w, down, i + w);
  }
  const SurfaceTexture& texture = world_.textures[static_cast<std::size_t>(patch_[i])];
  // The pixel's footprint is the parallelogram x + x_u du + x_v dv (|du|, |dv| <= 1/2).
  const double reach_x = 0.5 * (std::fabs(x_u) + std::fabs(x_v)), reach_y = 0.5 * (std::fabs(y_u) + std::fabs(y_v));
  const double x = tex_x_[i], y = tex_y_[i], scale = texture.texels_per_cell();
  // (Truncation, not floor: below 0 the box is clamped to the surface's first texel either way.)
  const auto column = static_cast<std::int64_t>((x - reach_x) * scale), row = static_cast<std::int64_t>((y - reach_y) * scale);
  if (column == static_cast<std::int64_t>((x + reach_x) * scale) && row == static_cast<std::int64_t>((y + reach_y) * scale)) {
    return texture.texel(column, row);  // the whole footprint in one texel (a near surface): its level, exactly
  }
  // Its bounding box over-blurs an oblique view (a long, thin parallelogram): where the box is
  // over 3 times the footprint, split the footprint along its longer side into m parts, each
  // averaged exactly over its own bounding box, m the sides' ratio rounded (at most 4).
  const double area = std::fabs(x_u * y_v - x_v * y_u);
  if (!(4 * reach_x * reach_y > 3 * area)) return texture.box_average(x - reach_x, x + reach_x, y - reach_y, y + reach_y);
  const double length2_u = x_u * x_u + y_u * y_u, length2_v = x_v * x_v + y_v * y_v;
  const double ratio = std::sqrt(std::max(length2_u, length2_v) / std::max(std::min(length2_u, length2_v), 1e-300));
  const int m = ratio >= 4 ? 4 : std::max(1, static_cast<int>(ratio + 0.5));
  if (m == 1) return texture.box_average(x - reach_x, x + reach_x, y - reach_y, y + reach_y);
  const bool along_u = length2_u >= length2_v;
  const double lx = along_u ? x_u : x_v, ly = along_u ? y_u : y_v, sx = along_u ? x_v : x_u, sy = along_u ? y_v : y_u;
  const double half_x = 0.5 * (std::fabs(lx) / m + std::fabs(sx)), half_y = 0.5 * (std::fabs(ly) / m + std::fabs(sy));
  double total = 0;
  for (int k = 0; k < m; ++k) {
    const double along = (k + 0.5) / m - 0.5;
    const double px = x + lx * along, py = y + ly * along;
    total += texture.box_average(px - half_x, px + half_x, py - half_y, py + half_y);
  }
  return static_cast<float>(total / m);
}

void ImageRenderer::shade(std::span<float> sum) const {
  const std::size_t w = camera_.width_px, h = camera_.height_px;
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      const std::size_t i = v * w + u;
      sum[i] += patch_[i] >= 0 ? surface_level(u, v) : patch_[i] == kBackFace ? kBackFaceLevel : kSkyLevel;
    }
  }
}

void ImageRenderer::render(std::span<const Eigen::Isometry3d> poses, std::span<std::uint8_t> image, std::mt19937_64& random) {
  std::fill(accumulated_.begin(), accumulated_.end(), 0.0F);
  for (const Eigen::Isometry3d& pose : poses) {
    trace(pose);
    shade(accumulated_);
  }
  const float scale = 1.0F / static_cast<float>(std::max<std::size_t>(poses.size(), 1));
  const auto gain = static_cast<float>(options_.gain);
  std::normal_distribution<float> noise(0.0F, static_cast<float>(options_.noise_sigma_levels));
  const bool noisy = options_.noise_sigma_levels > 0;
  for (std::size_t i = 0; i < accumulated_.size() && i < image.size(); ++i) {
    float value = 128.0F + gain * (accumulated_[i] * scale - 128.0F);
    if (noisy) value += noise(random);
    image[i] = static_cast<std::uint8_t>(std::clamp(value, 0.0F, 255.0F) + 0.5F);  // rounded (non-negative)
  }
}

bool nearly_blank(std::span<const std::uint8_t> image, double sky_share) {
  if (sky_share > 0.5 || image.empty()) return true;
  double sum = 0, sum2 = 0;
  for (const std::uint8_t level : image) {
    sum += level;
    sum2 += static_cast<double>(level) * level;
  }
  const double n = static_cast<double>(image.size()), mean = sum / n;
  return std::sqrt(std::max(sum2 / n - mean * mean, 0.0)) < 4;
}

}  // namespace vimu::host::camera
