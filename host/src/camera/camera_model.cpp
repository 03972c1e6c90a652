#include "vimu/host/camera/camera_model.hpp"

#include <cmath>
#include <vector>

namespace vimu::host::camera {
namespace {

// The radial map of each model: radtan r -> r (1 + k1 r^2 + k2 r^4) (the tangential terms are
// small and left out of the range), equidistant theta -> theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8).
double radial_map(const CameraModel& m, double r) {
  const double r2 = r * r;
  const std::array<double, 4>& k = m.coefficients;
  if (m.distortion == Distortion::RadialTangential) return r * (1 + r2 * (k[0] + r2 * k[1]));
  return r * (1 + r2 * (k[0] + r2 * (k[1] + r2 * (k[2] + r2 * k[3]))));
}

// The first radius where the radial map stops increasing, by a fine scan (1e-4 steps): the
// polynomials are smooth, so a fold between two steps cannot hide.
double one_to_one_limit(const CameraModel& m) {
  if (m.distortion == Distortion::None) return INFINITY;
  const double end = m.distortion == Distortion::Equidistant ? 1.5707963267948966 : 20.0;
  constexpr double kStep = 1e-4;
  double previous = 0;
  for (double r = kStep; r < end; r += kStep) {
    const double value = radial_map(m, r);
    if (!(value > previous)) return r - kStep;
    previous = value;
  }
  return end;
}

CameraModel make(const char* name, std::uint32_t width, std::uint32_t height, std::array<double, 4> f_c, Distortion d,
                 std::array<double, 4> coefficients, const Eigen::Matrix4d& body_to_camera) {
  CameraModel m;
  m.name = name;
  m.width_px = width;
  m.height_px = height;
  m.fx_px = f_c[0];
  m.fy_px = f_c[1];
  m.cx_px = f_c[2];
  m.cy_px = f_c[3];
  m.distortion = d;
  m.coefficients = coefficients;
  m.body_to_camera.matrix() = body_to_camera;
  finish_model(m);
  return m;
}

const std::vector<CameraModel>& course_cameras() {
  static const std::vector<CameraModel> cameras = [] {
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    // vio_data_simulation's R_bc (the camera looks out of the course, at the house) and t_bc.
    t.topLeftCorner<3, 3>() << 0, 0, -1, -1, 0, 0, 0, 1, 0;
    t.topRightCorner<3, 1>() << 0.05, 0.04, 0.03;
    return std::vector<CameraModel>{make("cam0", 640, 640, {460, 460, 255, 255}, Distortion::None, {}, t)};
  }();
  return cameras;
}

const std::vector<CameraModel>& euroc_cameras() {
  static const std::vector<CameraModel> cameras = [] {
    // The EuRoC MAV dataset's mav0/cam0 and cam1 sensor.yaml (T_BS, intrinsics, distortion).
    Eigen::Matrix4d t0;
    t0 << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975, 0.999557249008, 0.0149672133247, 0.025715529948,
        -0.064676986768, -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949, 0, 0, 0, 1;
    Eigen::Matrix4d t1;
    t1 << 0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556, 0.999598781151, 0.0130119051815, 0.0251588363115,
        0.0453689425024, -0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038, 0, 0, 0, 1;
    // The published rotations are orthonormal to ~1e-9; re-orthonormalize so T_BC is rigid.
    for (Eigen::Matrix4d* t : {&t0, &t1}) {
      t->topLeftCorner<3, 3>() = Eigen::Quaterniond(Eigen::Matrix3d(t->topLeftCorner<3, 3>())).normalized().toRotationMatrix();
    }
    return std::vector<CameraModel>{make("cam0", 752, 480, {458.654, 457.296, 367.215, 248.375}, Distortion::RadialTangential,
                                         {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05}, t0),
                                    make("cam1", 752, 480, {457.587, 456.134, 379.999, 255.238}, Distortion::RadialTangential,
                                         {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05}, t1)};
  }();
  return cameras;
}

constexpr CameraProfile kProfiles[] = {
    {"course", "vio_data_simulation's camera: 640 x 640, fx = fy = 460, cx = cy = 255, no distortion"},
    {"euroc", "EuRoC MAV stereo (cam0, cam1): 752 x 480, radial-tangential"},
};

}  // namespace

std::string_view distortion_name(Distortion distortion) {
  switch (distortion) {
    case Distortion::None:
      return "none";
    case Distortion::RadialTangential:
      return "radial-tangential";
    case Distortion::Equidistant:
      return "equidistant";
  }
  return "none";
}

std::string finish_model(CameraModel& m) {
  if (m.width_px == 0 || m.height_px == 0 || m.width_px > 16384 || m.height_px > 16384) {
    return "resolution must be 1..16384 pixels each way";
  }
  for (const double v : {m.fx_px, m.fy_px}) {
    if (!std::isfinite(v) || !(v > 0)) return "focal lengths must be positive and finite";
  }
  for (const double v : {m.cx_px, m.cy_px}) {
    if (!std::isfinite(v)) return "the principal point must be finite";
  }
  for (const double k : m.coefficients) {
    if (!std::isfinite(k)) return "distortion coefficients must be finite";
  }
  if (!std::isfinite(m.time_offset_s) || std::fabs(m.time_offset_s) > 1.0) return "the time offset must be within 1 s";
  const Eigen::Matrix3d r = m.body_to_camera.linear();
  if (!m.body_to_camera.matrix().allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0) {
    return "T_BC must be a rigid transform (a rotation matrix and a translation)";
  }
  m.max_valid_radius = one_to_one_limit(m);
  if (!(m.max_valid_radius > 0.01)) return "the distortion folds back at the image centre";
  return {};
}

Eigen::Vector2d distort(const CameraModel& m, const Eigen::Vector2d& n) {
  const std::array<double, 4>& k = m.coefficients;
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  switch (m.distortion) {
    case Distortion::None:
      return n;
    case Distortion::RadialTangential: {
      const double radial = 1 + r2 * (k[0] + r2 * k[1]);
      return {x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x), y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y};
    }
    case Distortion::Equidistant: {
      const double r = std::sqrt(r2);
      if (r < 1e-12) return n;
      const double theta = std::atan(r);
      const double t2 = theta * theta;
      const double theta_d = theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
      return n * (theta_d / r);
    }
  }
  return n;
}

std::optional<Projection> project(const CameraModel& m, const Eigen::Vector3d& p) {
  if (!(p.z() > 0) || !p.allFinite()) return std::nullopt;
  Projection out;
  out.depth_m = p.z();
  out.normalized = p.head<2>() / p.z();
  const double r = out.normalized.norm();
  const double range = m.distortion == Distortion::Equidistant ? std::atan(r) : r;
  if (!(range <= m.max_valid_radius)) return std::nullopt;
  const Eigen::Vector2d d = distort(m, out.normalized);
  out.pixel = {m.fx_px * d.x() + m.cx_px, m.fy_px * d.y() + m.cy_px};
  return out;
}

bool in_image(const CameraModel& m, const Eigen::Vector2d& pixel) {
  return pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() <= static_cast<double>(m.width_px) - 1 &&
         pixel.y() <= static_cast<double>(m.height_px) - 1;
}

std::span<const CameraProfile> camera_profiles() { return kProfiles; }

std::span<const CameraModel> find_camera_profile(std::string_view name) {
  if (name == "course") return course_cameras();
  if (name == "euroc") return euroc_cameras();
  return {};
}

}  // namespace vimu::host::camera
