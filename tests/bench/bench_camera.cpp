// Google Benchmark: rendering camera images (host/camera/renderer) of the room around a
// course-sized box, the camera moving on an ellipse inside it (EuRoC's 752 x 480 frames).
// Run: build/release/tests/bench/bench_camera
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "vimu/host/camera/camera_model.hpp"
#include "vimu/host/camera/landmarks.hpp"
#include "vimu/host/camera/renderer.hpp"

namespace {

using namespace vimu::host::camera;

CameraModel camera_752x480(Distortion distortion) {
  CameraModel m;
  m.width_px = 752;
  m.height_px = 480;
  m.fx_px = m.fy_px = 458;
  m.cx_px = 367.2;
  m.cy_px = 248.4;
  m.distortion = distortion;
  if (distortion == Distortion::RadialTangential) m.coefficients = {-0.28, 0.07, 2e-4, 2e-5};
  finish_model(m);
  return m;
}

// Level, from an ellipse of radii 15 and 20 m at 5 m height, looking outwards (at the near
// wall) or inwards (across the room: its far side 40 to 60 m away, texels under a pixel).
Eigen::Isometry3d world_to_camera(int frame, bool inwards) {
  const double angle = 0.05 * frame;
  const Eigen::Vector3d centre(15 * std::cos(angle), 20 * std::sin(angle), 5);
  const Eigen::Vector3d out = Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.1).normalized();
  const Eigen::Vector3d forward = inwards ? Eigen::Vector3d(-out.x(), -out.y(), out.z()) : out;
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

// The room vimu synth builds around the course (its box, clearance at its 7.3 m/s top speed).
void render_frames(benchmark::State& state, Distortion distortion, bool inwards) {
  RoomOptions options;
  options.max_speed_m_s = 7.3;
  const LandmarkWorld world = room_world(Eigen::AlignedBox3d(Eigen::Vector3d(-15, -20, 4), Eigen::Vector3d(15, 20, 6)), options);
  ImageRenderer renderer(camera_752x480(distortion), world, RenderOptions{});
  std::vector<std::uint8_t> image(752 * 480);
  std::mt19937_64 random(1);
  int frame = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d pose = world_to_camera(frame++, inwards);
    renderer.render({&pose, 1}, image, random);
    benchmark::DoNotOptimize(image.data());
  }
  state.SetItemsProcessed(state.iterations());  // frames
}

void BM_Render752x480PinholeNearWall(benchmark::State& state) { render_frames(state, Distortion::None, false); }
void BM_Render752x480RadTanNearWall(benchmark::State& state) { render_frames(state, Distortion::RadialTangential, false); }
void BM_Render752x480RadTanAcrossTheRoom(benchmark::State& state) { render_frames(state, Distortion::RadialTangential, true); }
BENCHMARK(BM_Render752x480PinholeNearWall)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render752x480RadTanNearWall)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Render752x480RadTanAcrossTheRoom)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
