#include "vimu/host/camera/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vimu::host::camera {
namespace {

constexpr float kSkyLevel = 128.0F;
constexpr float kBackFaceLevel = 40.0F;
constexpr float kMeanLevel = 126.25F;  // the mean of dark (20..100) and light (150..235) cells
constexpr std::int8_t kSky = -1, kBackFace = -2;

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finalizer: a well-spread hash of the cell index
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31U);
}

// The exact average of the cell texture over the box [x0, x1] x [y0, y1] (in cells).
float box_average(std::uint32_t seed, double x0, double x1, double y0, double y1) {
  const auto i0 = static_cast<std::int64_t>(std::floor(x0)), i1 = static_cast<std::int64_t>(std::floor(x1));
  const auto j0 = static_cast<std::int64_t>(std::floor(y0)), j1 = static_cast<std::int64_t>(std::floor(y1));
  if ((i1 - i0 + 1) * (j1 - j0 + 1) > 36) return kMeanLevel;  // far away: many cells per pixel
  double sum = 0;
  for (std::int64_t i = i0; i <= i1; ++i) {
    const double wx = std::min(x1, static_cast<double>(i + 1)) - std::max(x0, static_cast<double>(i));
    for (std::int64_t j = j0; j <= j1; ++j) {
      const double wy = std::min(y1, static_cast<double>(j + 1)) - std::max(y0, static_cast<double>(j));
      sum += wx * wy * cell_level(seed, i, j);
    }
  }
  return static_cast<float>(sum / ((x1 - x0) * (y1 - y0)));
}

}  // namespace

std::uint8_t cell_level(std::uint32_t seed, std::int64_t i, std::int64_t j) {
  const std::uint64_t h = mix((static_cast<std::uint64_t>(seed) << 48U) ^ (static_cast<std::uint64_t>(i) << 24U) ^
                              static_cast<std::uint64_t>(j) ^ (static_cast<std::uint64_t>(j) << 56U));
  const bool light = ((i + j) & 1) != 0;
  return static_cast<std::uint8_t>(light ? 150 + h % 86 : 20 + h % 81);
}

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

ImageRenderer::ImageRenderer(const CameraModel& camera, const LandmarkWorld& world, double cell_m, const RenderOptions& options)
    : camera_(camera), world_(world), cell_m_(cell_m), options_(options) {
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
  patch_.resize(pixels);
  tex_x_.resize(pixels);
  tex_y_.resize(pixels);
  cell_.resize(2 * pixels);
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
                       static_cast<float>(1 / p.edge_b_m.squaredNorm()), static_cast<float>(p.edge_a_m.norm() / cell_m_),
                       static_cast<float>(p.edge_b_m.norm() / cell_m_)});
  }
  const Eigen::Index pixels = rays_.cols();
  for (Eigen::Index k = 0; k < pixels; ++k) {
    const Eigen::Vector3f d = rays_.col(k);
    std::int8_t hit = kSky;
    float best = std::numeric_limits<float>::infinity(), tx = 0, ty = 0;
    if (!std::isnan(d.x())) {
      for (std::size_t p = 0; p < patches.size(); ++p) {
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
    }
    const auto i = static_cast<std::size_t>(k);
    patch_[i] = hit;
    tex_x_[i] = tx;
    tex_y_[i] = ty;
    cell_[2 * i] = static_cast<std::int32_t>(std::floor(tx));
    cell_[2 * i + 1] = static_cast<std::int32_t>(std::floor(ty));
  }
}

void ImageRenderer::shade(std::span<float> sum) const {
  const std::size_t w = camera_.width_px, h = camera_.height_px;
  // The texture-space derivative towards a neighbour on the same patch (central where both are).
  auto derivative = [&](const std::vector<float>& t, std::size_t i, std::size_t before, std::size_t after, bool has_before,
                        bool has_after) {
    const bool b = has_before && patch_[before] == patch_[i], a = has_after && patch_[after] == patch_[i];
    if (a && b) return 0.5 * (static_cast<double>(t[after]) - t[before]);
    if (a) return static_cast<double>(t[after]) - t[i];
    if (b) return static_cast<double>(t[i]) - t[before];
    return 0.0;
  };
  // A pixel whose four neighbours' centres lie in its own cell has its whole footprint (the
  // square between them) in that cell too: its level, exactly, without the footprint.
  auto same_cell = [&](std::size_t i, std::size_t j) {
    return patch_[j] == patch_[i] && cell_[2 * j] == cell_[2 * i] && cell_[2 * j + 1] == cell_[2 * i + 1];
  };
  std::uint32_t last_seed = 0;
  std::int64_t last_i = INT64_MIN, last_j = INT64_MIN;
  float last_level = 0;
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      const std::size_t i = v * w + u;
      if (patch_[i] >= 0 && u > 0 && u + 1 < w && v > 0 && v + 1 < h && same_cell(i, i - 1) && same_cell(i, i + 1) &&
          same_cell(i, i - w) && same_cell(i, i + w)) {
        const std::uint32_t seed = world_.patches[static_cast<std::size_t>(patch_[i])].texture_seed;
        if (seed != last_seed || cell_[2 * i] != last_i || cell_[2 * i + 1] != last_j) {
          last_seed = seed;
          last_i = cell_[2 * i];
          last_j = cell_[2 * i + 1];
          last_level = cell_level(seed, last_i, last_j);
        }
        sum[i] += last_level;
        continue;
      }
      float level = kSkyLevel;
      if (patch_[i] == kBackFace) {
        level = kBackFaceLevel;
      } else if (patch_[i] >= 0) {
        const bool left = u > 0, right = u + 1 < w, up = v > 0, down = v + 1 < h;
        const std::size_t before_u = i - (left ? 1 : 0), after_u = i + (right ? 1 : 0);
        const std::size_t before_v = i - (up ? w : 0), after_v = i + (down ? w : 0);
        const double x_u = derivative(tex_x_, i, before_u, after_u, left, right);
        const double x_v = derivative(tex_x_, i, before_v, after_v, up, down);
        const double y_u = derivative(tex_y_, i, before_u, after_u, left, right);
        const double y_v = derivative(tex_y_, i, before_v, after_v, up, down);
        // The pixel's footprint is the parallelogram x + x_u du + x_v dv (|du|, |dv| <= 1/2).
        // Its bounding box over-blurs an oblique view; split the pixel into n x n parts, each
        // averaged exactly over its own (n times smaller) box, n from the box/parallelogram ratio.
        const double reach_x = 0.5 * (std::fabs(x_u) + std::fabs(x_v)), reach_y = 0.5 * (std::fabs(y_u) + std::fabs(y_v));
        const std::uint32_t seed = world_.patches[static_cast<std::size_t>(patch_[i])].texture_seed;
        const double cell_x = std::floor(tex_x_[i]), cell_y = std::floor(tex_y_[i]);
        if (tex_x_[i] - reach_x >= cell_x && tex_x_[i] + reach_x < cell_x + 1 && tex_y_[i] - reach_y >= cell_y &&
            tex_y_[i] + reach_y < cell_y + 1) {
          // The whole footprint inside one cell (most pixels): its level, exactly.
          sum[i] += cell_level(seed, static_cast<std::int64_t>(cell_x), static_cast<std::int64_t>(cell_y));
          continue;
        }
        const double box = 4 * reach_x * reach_y;
        const double area = std::fabs(x_u * y_v - x_v * y_u);
        const int n = area > 0 ? std::clamp(static_cast<int>(std::ceil(std::sqrt(box / area))), 1, 4) : 1;
        const double half_x = std::max(reach_x / n, 1e-4), half_y = std::max(reach_y / n, 1e-4);
        double total = 0;
        for (int a = 0; a < n; ++a) {
          const double du = (a + 0.5) / n - 0.5;
          for (int b = 0; b < n; ++b) {
            const double dv = (b + 0.5) / n - 0.5;
            const double x = tex_x_[i] + x_u * du + x_v * dv, y = tex_y_[i] + y_u * du + y_v * dv;
            total += box_average(seed, x - half_x, x + half_x, y - half_y, y + half_y);
          }
        }
        level = static_cast<float>(total / (n * n));
      }
      sum[i] += level;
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

}  // namespace vimu::host::camera
