#pragma once
// The camera side of a synthesized dataset, per camera camN:
//   mav0/camN/data_tum.txt      camera poses T_WC = T_WB T_BC (TUM, full precision)
//   mav0/camN/sensor.yaml       EuRoC keys: T_BS, rate_hz, resolution, camera_model, intrinsics,
//                               distortion_model, distortion_coefficients
//   mav0/camN/observations.csv  with features: #timestamp [ns],landmark_id,u [px],v [px]
//   mav0/camN/data.csv, data/<ns>.png  with images: EuRoC's list (#timestamp [ns],filename) and
//                               8-bit grey PNGs rendered from the world's textured patches
// and for the dataset: landmarks.csv, patches.csv (the planes), and in the course simulator's
// layout all_points.txt and keyframe/all_points_K.txt ("x y z 1 x_n y_n") and
// keyframe/all_lines_K.txt ("x1_n y1_n x2_n y2_n") for cam0.
// Frame times: the trigger at IMU time t fires every camera; camN stamps it t - time_offset.
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/io/line_file.hpp"
#include "vimu/host/trajectory/euroc_format.hpp"
#include "vimu/host/dataset/camera_rig.hpp"
#include "vimu/host/camera/landmarks.hpp"
#include "vimu/host/camera/observations.hpp"
#include "vimu/host/camera/renderer.hpp"

namespace vimu::host::dataset {

struct CameraOutputOptions {
  double rate_hz = 20;
  bool features = false;
  double pixel_noise_px = 0;
  bool images = false;
  double exposure_s = 0;  // motion blur: the image averages the motion over this time
  camera::RenderOptions render;
  std::uint64_t seed = 1;
  camera::VisibilityRules rules;
  std::string comment;
  // Called with each rendered image, cameras in order (a ROS 2 bag records them).
  std::function<void(std::size_t camera, std::int64_t stamp_ns, std::span<const std::uint8_t> pixels)> on_image;
};

// The camera trigger, in IMU time, up to end_ns, skipping any trigger a camera (with its
// timeshift_cam_imu) would stamp before start_ns. When the IMU rate is a whole multiple D of the
// camera rate, trigger k is IMU sample k * D itself (sample_time_ns(k * D)): what
// `vimu emulate --camera-trigger LINE:D` pulses, after samples 0, D, 2D, ...; otherwise every
// 1 / rate_hz from the first allowed instant.
class CameraTrigger {
 public:
  using SampleTime = std::function<std::int64_t(std::uint64_t sample)>;
  CameraTrigger(const CameraRig& rig, std::int64_t start_ns, std::int64_t end_ns, double rate_hz, double imu_rate_hz,
                SampleTime sample_time_ns);
  // Calls fire(trigger_ns) for every trigger due at or before time_ns.
  template <class Fire>
  void fire_until(std::int64_t time_ns, Fire&& fire) {
    for (std::int64_t t = next(); t <= time_ns && t <= end_ns_; t = next()) {
      if (t >= first_ns_) {
        fire(t);
        ++fired_;
      }
      ++index_;
    }
  }
  std::uint64_t count() const { return fired_; }
  std::uint64_t divider() const { return divider_; }  // 0: not locked to the IMU samples

 private:
  std::int64_t next() const;
  std::int64_t first_ns_, end_ns_;
  double rate_hz_;
  std::uint64_t divider_ = 0;
  SampleTime sample_time_ns_;
  std::uint64_t index_ = 0, fired_ = 0;
};

class CameraOutput {
 public:
  CameraOutput(const std::string& root, const CameraRig& rig, const camera::LandmarkWorld* world, const CameraOutputOptions& options);
  using BodyPose = std::function<Eigen::Isometry3d(std::int64_t time_ns)>;  // T_WB at an IMU time
  // One trigger at IMU time trigger_ns (the middle of the exposure).
  void frame(std::int64_t trigger_ns, const BodyPose& body_pose);
  void close();
  std::uint64_t frames() const { return frames_; }
  std::uint64_t observations() const { return observations_; }
  std::uint64_t images() const { return images_; }
  // Per camera, the images a front end cannot use (camera::nearly_blank).
  const std::vector<std::uint64_t>& blank_images() const { return blank_images_; }

 private:
  void write_features(std::size_t camera, std::int64_t stamp_ns, const Eigen::Isometry3d& world_camera);
  // Renders and writes camera `index`'s PNG (cameras run in parallel: each has its own buffer
  // and noise generator, so the images do not depend on the order they finish in).
  void write_image(std::size_t index, std::int64_t trigger_ns, std::int64_t stamp_ns, const Eigen::Isometry3d& world_body,
                   const BodyPose& body_pose);
  std::string root_;
  const CameraRig& rig_;
  const camera::LandmarkWorld* world_;
  CameraOutputOptions options_;
  std::vector<io::LineFile> poses_, observation_files_, image_lists_;
  std::vector<std::unique_ptr<camera::ImageRenderer>> renderers_;
  std::vector<std::vector<std::uint8_t>> images_of_;
  std::vector<std::mt19937_64> image_random_;
  std::mt19937_64 random_;
  std::uint64_t frames_ = 0, observations_ = 0, images_ = 0;
  std::vector<std::uint64_t> blank_images_;
};

}  // namespace vimu::host::dataset
