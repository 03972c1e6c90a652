#include "vimu/host/camera/texture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace vimu::host::camera {
namespace {

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finalizer: a well-spread hash of a cell's key
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31U);
}

std::uint64_t cell_key(std::uint32_t seed, std::uint64_t octave, std::int64_t i, std::int64_t j) {
  return ((((static_cast<std::uint64_t>(seed) * 0x100000001B3ULL) ^ octave) * 0x9E3779B97F4A7C15ULL ^ static_cast<std::uint64_t>(i)) *
          0xC2B2AE3D27D4EB4FULL) ^
         static_cast<std::uint64_t>(j);
}

// Amplitudes (grey levels) of the octaves finer than the mosaic, before the surface's
// style factor: each about 0.7 of the one before, so no scale dominates the corners of the next.
constexpr std::array<double, SurfaceTexture::kMaxOctaves - 1> kOctaveAmplitude = {28, 20, 14, 10};

// A uniform number in [-1, 1] from a hash.
double signed_unit(std::uint64_t h) { return static_cast<double>(h >> 11U) * 0x1.0p-52 - 1.0; }

// The surface's style: its fine octaves 0.6 .. 1.4 times the base amplitudes.
double surface_style(std::uint32_t seed) { return 0.6 + 0.8 * (static_cast<double>(mix(cell_key(seed, 99, 0, 0)) >> 11U) * 0x1.0p-53); }

}  // namespace

std::uint8_t cell_level(std::uint32_t seed, std::int64_t i, std::int64_t j) {
  const std::uint64_t h = mix(cell_key(seed, 0, i, j));
  return static_cast<std::uint8_t>((h & 1U) != 0 ? 160 + (h >> 1U) % 66 : 30 + (h >> 1U) % 66);
}

int corner_contrast(std::uint32_t seed, std::int64_t i, std::int64_t j) {
  const int a = cell_level(seed, i - 1, j - 1), b = cell_level(seed, i, j - 1), c = cell_level(seed, i - 1, j), d = cell_level(seed, i, j);
  return std::min({std::abs(a - b), std::abs(c - d), std::abs(a - c), std::abs(b - d)});
}

SurfaceTexture::SurfaceTexture(std::uint32_t seed, double cells_a, double cells_b, const Detail& detail) {
  if (!(cells_a > 0) || !(cells_b > 0) || !std::isfinite(cells_a) || !std::isfinite(cells_b)) {
    throw std::invalid_argument("SurfaceTexture: the surface needs a positive, finite size in cells");
  }
  int octaves = std::clamp(detail.octaves, 1, kMaxOctaves);
  const double longest = std::max(cells_a, cells_b);
  while (octaves > 1 && std::ceil(longest * (1 << (octaves - 1))) > static_cast<double>(kMaxTexelsPerSide)) --octaves;
  if (std::ceil(longest) > static_cast<double>(kMaxTexelsPerSide)) {
    throw std::invalid_argument("SurfaceTexture: the surface is over 4096 cells across");
  }
  texels_per_cell_ = 1 << (octaves - 1);
  width_ = static_cast<std::int64_t>(std::ceil(cells_a * texels_per_cell_));
  height_ = static_cast<std::int64_t>(std::ceil(cells_b * texels_per_cell_));
  build_levels(seed, octaves, detail);
  sums_.assign(static_cast<std::size_t>((width_ + 1) * (height_ + 1)), 0);
  for (std::int64_t j = 0; j < height_; ++j) {
    std::uint32_t row = 0;
    for (std::int64_t i = 0; i < width_; ++i) {
      row += texels_[static_cast<std::size_t>(j * width_ + i)];
      sums_[static_cast<std::size_t>((j + 1) * (width_ + 1) + i + 1)] = sums_[static_cast<std::size_t>(j * (width_ + 1) + i + 1)] + row;
    }
  }
}

void SurfaceTexture::build_levels(std::uint32_t seed, int octaves, const Detail& detail) {
  // Cleared corners: within half a cell of one, only the mosaic is drawn, so the corner is four
  // flat quadrants.
  const std::int64_t corners_a = width_ / texels_per_cell_ + 2, corners_b = height_ / texels_per_cell_ + 2;
  std::vector<std::uint8_t> cleared(static_cast<std::size_t>(corners_a * corners_b), 0);
  for (const auto& [i, j] : detail.clear_corners) {
    if (i >= 0 && j >= 0 && i < corners_a && j < corners_b) cleared[static_cast<std::size_t>(j * corners_a + i)] = 1;
  }
  const std::int64_t half_cell = std::max<std::int64_t>(texels_per_cell_ / 2, 1);
  const double style = surface_style(seed);
  texels_.resize(static_cast<std::size_t>(width_ * height_));
  const double texel_cells = 1.0 / texels_per_cell_;
  for (std::int64_t j = 0; j < height_; ++j) {
    for (std::int64_t i = 0; i < width_; ++i) {
      double level = cell_level(seed, i / texels_per_cell_, j / texels_per_cell_);
      const bool clear = cleared[static_cast<std::size_t>((j / half_cell + 1) / 2 * corners_a + (i / half_cell + 1) / 2)] != 0;
      for (int o = 1; o < (clear ? 1 : octaves); ++o) {
        const std::int64_t size = texels_per_cell_ >> o;  // texels per cell of this octave
        level += style * kOctaveAmplitude[static_cast<std::size_t>(o - 1)] *
                 signed_unit(mix(cell_key(seed, static_cast<std::uint64_t>(o), i / size, j / size)));
      }
      if (detail.brightness) {
        level *= detail.brightness((static_cast<double>(i) + 0.5) * texel_cells, (static_cast<double>(j) + 0.5) * texel_cells);
      }
      texels_[static_cast<std::size_t>(j * width_ + i)] = static_cast<std::uint8_t>(std::lround(std::clamp(level, 0.0, 255.0)));
    }
  }
}

std::uint8_t SurfaceTexture::texel(std::int64_t i, std::int64_t j) const {
  i = std::clamp<std::int64_t>(i, 0, width_ - 1);
  j = std::clamp<std::int64_t>(j, 0, height_ - 1);
  return texels_[static_cast<std::size_t>(j * width_ + i)];
}

float SurfaceTexture::level(double x, double y) const {
  return texel(static_cast<std::int64_t>(std::floor(x * texels_per_cell_)), static_cast<std::int64_t>(std::floor(y * texels_per_cell_)));
}

double SurfaceTexture::integral(double x, double y) const {
  const auto i = std::min(static_cast<std::int64_t>(x), width_ - 1), j = std::min(static_cast<std::int64_t>(y), height_ - 1);
  const double fx = x - static_cast<double>(i), fy = y - static_cast<double>(j);
  const std::size_t row = static_cast<std::size_t>(width_ + 1);
  const std::size_t at = static_cast<std::size_t>(j) * row + static_cast<std::size_t>(i);
  const double s00 = sums_[at], s10 = sums_[at + 1], s01 = sums_[at + row], s11 = sums_[at + row + 1];
  return s00 + fx * (s10 - s00) + fy * (s01 - s00) + fx * fy * (s11 - s10 - s01 + s00);
}

float SurfaceTexture::box_average(double x0, double x1, double y0, double y1) const {
  const double scale = texels_per_cell_;
  const double w = static_cast<double>(width_), h = static_cast<double>(height_);
  x0 = std::clamp(x0 * scale, 0.0, w);
  x1 = std::clamp(x1 * scale, 0.0, w);
  y0 = std::clamp(y0 * scale, 0.0, h);
  y1 = std::clamp(y1 * scale, 0.0, h);
  // A box under 1e-4 texel^2 (a hundredth of a texel across) lies in at most a few texels: its
  // centre's level, where the integrals' rounding (relative 1e-16 of sums up to 2^32) would show.
  const double area = (x1 - x0) * (y1 - y0);
  if (!(area > 1e-4)) return texel(static_cast<std::int64_t>(0.5 * (x0 + x1)), static_cast<std::int64_t>(0.5 * (y0 + y1)));
  const auto i0 = static_cast<std::int64_t>(x0), j0 = static_cast<std::int64_t>(y0);
  const std::int64_t i1 = std::min(static_cast<std::int64_t>(x1), width_ - 1), j1 = std::min(static_cast<std::int64_t>(y1), height_ - 1);
  if (i1 - i0 > 2 || j1 - j0 > 2) {
    return static_cast<float>((integral(x1, y1) - integral(x0, y1) - integral(x1, y0) + integral(x0, y0)) / area);
  }
  if (i1 - i0 <= 1 && j1 - j0 <= 1) {
    // At most 2 x 2 texels (a pixel under a texel wide: the most common case of all).
    const double xa = x0 - static_cast<double>(i0), xb = x1 - static_cast<double>(i0);
    const double ya = y0 - static_cast<double>(j0), yb = y1 - static_cast<double>(j0);
    const double wx0 = std::min(xb, 1.0) - xa, wx1 = std::max(xb - 1, 0.0), wy0 = std::min(yb, 1.0) - ya, wy1 = std::max(yb - 1, 0.0);
    const std::size_t c0 = static_cast<std::size_t>(i0), c1 = static_cast<std::size_t>(std::min(i0 + 1, width_ - 1));
    const std::uint8_t* r0 = &texels_[static_cast<std::size_t>(j0 * width_)];
    const std::uint8_t* r1 = &texels_[static_cast<std::size_t>(std::min(j0 + 1, height_ - 1) * width_)];
    return static_cast<float>((wy0 * (wx0 * r0[c0] + wx1 * r0[c1]) + wy1 * (wx0 * r1[c0] + wx1 * r1[c1])) / area);
  }
  // At most 3 x 3 texels (a pixel about a texel wide, the common case): their overlaps directly,
  // without branches (a column or row past the box has weight 0; its index is kept in range).
  const double xa = x0 - static_cast<double>(i0), xb = x1 - static_cast<double>(i0);
  const double ya = y0 - static_cast<double>(j0), yb = y1 - static_cast<double>(j0);
  std::array<double, 3> wx{}, wy{};
  std::array<std::size_t, 3> column{}, row{};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto at = static_cast<double>(k);
    wx[k] = std::max(0.0, std::min(xb, at + 1) - std::max(xa, at));
    wy[k] = std::max(0.0, std::min(yb, at + 1) - std::max(ya, at));
    column[k] = static_cast<std::size_t>(std::min(i0 + static_cast<std::int64_t>(k), width_ - 1));
    row[k] = static_cast<std::size_t>(std::min(j0 + static_cast<std::int64_t>(k), height_ - 1)) * static_cast<std::size_t>(width_);
  }
  double sum = 0;
  for (std::size_t r = 0; r < 3; ++r) {
    const std::uint8_t* line = &texels_[row[r]];
    sum += wy[r] * (wx[0] * line[column[0]] + wx[1] * line[column[1]] + wx[2] * line[column[2]]);
  }
  return static_cast<float>(sum / area);
}

}  // namespace vimu::host::camera
