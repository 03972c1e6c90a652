#pragma once
// A camera as Kalibr calibrates it: pinhole intrinsics, a distortion model (radial-tangential
// or equidistant), resolution, the extrinsic T_BC (camera pose in the IMU body frame) and a
// time offset. Pixel coordinates follow OpenCV and Kalibr: (0, 0) is the centre of the top-left
// pixel, u to the right, v down; the camera looks along +z.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

namespace vimu::host::camera {

enum class Distortion : std::uint8_t {
  None,
  RadialTangential,  // k1 k2 p1 p2 (OpenCV's first four; Kalibr "radtan", EuRoC "radial-tangential")
  Equidistant,       // k1 k2 k3 k4 on the angle (OpenCV fisheye; Kalibr and EuRoC "equidistant")
};
std::string_view distortion_name(Distortion distortion);  // EuRoC's names: none, radial-tangential, equidistant

struct CameraModel {
  std::string name = "cam0";
  std::uint32_t width_px = 0, height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  Distortion distortion = Distortion::None;
  std::array<double, 4> coefficients{};
  Eigen::Isometry3d body_to_camera = Eigen::Isometry3d::Identity();  // T_BC: p_B = T_BC p_C
  // Kalibr's timeshift_cam_imu: t_imu = t_cam + time_offset_s.
  double time_offset_s = 0;
  // The largest normalized radius (radtan) or ray angle (equidistant) the distortion maps
  // one-to-one; beyond it the polynomial folds back and a point outside the view would land
  // inside the image. Set by finish_model().
  double max_valid_radius = 0;
};

// Checks the numbers (positive focal lengths, a resolution, finite coefficients, a rigid T_BC)
// and sets max_valid_radius. Returns what is wrong, or an empty string.
std::string finish_model(CameraModel& model);

// Normalized image coordinates (x/z, y/z) to distorted normalized coordinates.
Eigen::Vector2d distort(const CameraModel& model, const Eigen::Vector2d& normalized);

struct Projection {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();  // undistorted x/z, y/z
  double depth_m = 0;                                    // z in the camera frame
};
// A point in the camera frame to the image; nothing when it is not in front of the camera or
// outside the distortion's one-to-one range. The pixel may lie outside the image.
std::optional<Projection> project(const CameraModel& model, const Eigen::Vector3d& point_camera_m);
// Pixel centres inside the image: 0 <= u <= width - 1, 0 <= v <= height - 1.
bool in_image(const CameraModel& model, const Eigen::Vector2d& pixel);

// Built-in cameras: "course" (vio_data_simulation: 640 x 640, f 460, c 255, R_bc, t_bc) and
// "euroc" (the EuRoC MAV VI-sensor's cam0 and cam1, 752 x 480, radial-tangential).
struct CameraProfile {
  std::string_view name;
  std::string_view description;
};
std::span<const CameraProfile> camera_profiles();
// The cameras of a built-in profile (one for course, two for euroc); empty for an unknown name.
std::span<const CameraModel> find_camera_profile(std::string_view name);

}  // namespace vimu::host::camera
