#pragma once
// A planar surface's texture as the renderer samples it: grey levels on a grid of texels whose
// box average over any rectangle is exact and O(1) (a summed-area table: the integral of a
// piecewise-constant function is bilinear inside each texel).
//
// The pattern, in units of the world's texture cell:
//   - a mosaic of cells, each dark (30..95) or light (160..225) at random, its level random too:
//     strong edges everywhere but no period, so a tracker cannot lock onto the wrong cell, as it
//     would on a checkerboard moved by about a cell; landmarks sit on the corners where all four
//     cells differ strongly (corner_contrast);
//   - finer octaves whose cells halve at each step (1/2, 1/4, ... of a cell, down to one texel),
//     each cell a random level of smaller amplitude: corners and edges at every scale, so a
//     surface seen from near or far has texture a front end can track.
// Each surface has its own seed: its levels and its octaves' amplitudes (a surface's "style").
// Lighting is baked in: each texel's level is the pattern's times the brightness at its centre
// (smooth across a texel), so box averages stay exact for the lit surface.
// Memory: width x height texels, 5 bytes each; at most kMaxTexelsPerSide per side (a larger
// surface gets fewer octaves).
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace vimu::host::camera {

class SurfaceTexture {
 public:
  static constexpr int kMaxOctaves = 5;  // the cell and four halvings: texels of 1/16 cell
  static constexpr std::int64_t kMaxTexelsPerSide = 4096;

  // The brightness factor at a point of the surface (in cells); none: 1 everywhere.
  using Brightness = std::function<double(double x_cells, double y_cells)>;
  struct Detail {
    int octaves = kMaxOctaves;  // 1 (the mosaic alone) .. kMaxOctaves; fewer where the side limit requires it
    Brightness brightness;
    // Cell corners (i, j: between cells i-1 and i, j-1 and j) drawn clean: within half a cell of
    // each, only the mosaic, so the corner is four flat quadrants that a corner detector refines
    // without bias (the world's landmarks).
    std::vector<std::pair<std::int64_t, std::int64_t>> clear_corners;
  };
  // A surface cells_a x cells_b cells (any positive size; the last cell may be partial).
  // Throws std::invalid_argument for a size that is not positive and finite or over 4096 cells.
  SurfaceTexture(std::uint32_t seed, double cells_a, double cells_b, const Detail& detail);
  SurfaceTexture(std::uint32_t seed, double cells_a, double cells_b) : SurfaceTexture(seed, cells_a, cells_b, Detail{}) {}

  int texels_per_cell() const { return texels_per_cell_; }
  std::int64_t width() const { return width_; }  // texels along a
  std::int64_t height() const { return height_; }
  // The level of the texel at texel indices (clamped to the surface).
  std::uint8_t texel(std::int64_t i, std::int64_t j) const;
  // The level at a point (in cells).
  float level(double x_cells, double y_cells) const;
  // The exact mean level over the box [x0, x1] x [y0, y1] (in cells), clamped to the surface;
  // a box of no area: the level at its corner.
  float box_average(double x0, double x1, double y0, double y1) const;

 private:
  void build_levels(std::uint32_t seed, int octaves, const Detail& detail);
  double integral(double x_texels, double y_texels) const;  // over [0, x] x [0, y]
  int texels_per_cell_ = 1;
  std::int64_t width_ = 0, height_ = 0;
  std::vector<std::uint8_t> texels_;  // row-major: j * width + i
  std::vector<std::uint32_t> sums_;   // (width + 1) x (height + 1): the sum of texels below and left
};

// The mosaic's level of cell (i, j) on a surface with this seed.
std::uint8_t cell_level(std::uint32_t seed, std::int64_t i, std::int64_t j);
// How well the corner between cells (i-1, j-1) .. (i, j) is defined when drawn clean: the least
// level difference across the four cell edges that meet there (both lines through the corner
// visible on both sides), before lighting.
int corner_contrast(std::uint32_t seed, std::int64_t i, std::int64_t j);

}  // namespace vimu::host::camera
