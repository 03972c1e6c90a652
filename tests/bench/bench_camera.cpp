// Google Benchmark: rendering camera images (host/camera/renderer) of the generated walls
// around a course-sized box, the camera moving on an ellipse inside it.
// Run: build/release/tests/bench/bench_camera   (issue 17's goal: >= 60 frames/s at 640 x 480, one core)
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "vimu/host/camera/camera_model.hpp"
#include "vimu/host/camera/landmarks.hpp"
#include "vimu/host/camera/renderer.hpp"

namespace {

using namespace vimu::host::camera;

CameraModel camera_640x480(Distortion distortion) {
  CameraModel m;
  m.width_px = 640;
  m.height_px = 480;
  m.fx_px = m.fy_px = 460;
  m.cx_px = 319.5;
  m.cy_px = 239.5;
  m.distortion = distortion;
  if (distortion == Distortion::RadialTangential) m.coefficients = {-0.28, 0.07, 2e-4, 2e-5};
  finish_model(m);
  return m;
}

// Looking outwards and level from an ellipse of radii 15 and 20 m at 5 m height.
Eigen::Isometry3d world_to_camera(int frame) {
  const double angle = 0.05 * frame;
  const Eigen::Vector3d centre(15 * std::cos(angle), 20 * std::sin(angle), 5);
  const Eigen::Vector3d forward = Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.1).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d r_wc;
  r_wc.col(0) = right;
  r_wc.col(1) = forward.cross(right);  // image down
  r_wc.col(2) = forward;
  Eigen::Isometry3d t_wc = Eigen::Isometry3d::Identity();
  t_wc.linear() = r_wc;
  t_wc.translation() = centre;
  return t_wc.inverse();
}

void render_frames(benchmark::State& state, Distortion distortion) {
  const LandmarkWorld world =
      generated_world(Eigen::AlignedBox3d(Eigen::Vector3d(-15, -20, 4), Eigen::Vector3d(15, 20, 6)), GeneratedWorldOptions{});
  ImageRenderer renderer(camera_640x480(distortion), world, world.texture_cell_m, RenderOptions{});
  std::vector<std::uint8_t> image(640 * 480);
  std::mt19937_64 random(1);
  int frame = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d pose = world_to_camera(frame++);
    renderer.render({&pose, 1}, image, random);
    benchmark::DoNotOptimize(image.data());
  }
  state.SetItemsProcessed(state.iterations());  // frames
}

void BM_Render640x480Pinhole(benchmark::State& state) { render_frames(state, Distortion::None); }
void BM_Render640x480RadTan(benchmark::State& state) { render_frames(state, Distortion::RadialTangential); }
BENCHMARK(BM_Render640x480Pinhole)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render640x480RadTan)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
