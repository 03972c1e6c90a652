#include "vimu/host/dataset/camera_rig.hpp"

#include <filesystem>
#include <stdexcept>

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include "vimu/host/io/number_parse.hpp"
#include "vimu/host/dataset/euroc_dataset.hpp"

namespace vimu::host::dataset {
namespace {

namespace camera = host::camera;

std::vector<double> numbers(const YAML::Node& node, const std::string& where, std::size_t count) {
  if (!node || !node.IsSequence() || node.size() != count) {
    throw std::runtime_error(fmt::format("{}: needs a list of {} numbers", where, count));
  }
  std::vector<double> values;
  for (const YAML::Node& item : node) {
    if (!item.IsScalar()) throw std::runtime_error(where + ": needs numbers, not lists");
    values.push_back(io::parse_number<double>(where, item.Scalar(), {-1e9, 1e9}));
  }
  return values;
}

Eigen::Matrix4d matrix4(const YAML::Node& node, const std::string& where) {
  if (!node || !node.IsSequence() || node.size() != 4) throw std::runtime_error(where + ": needs 4 rows of 4 numbers");
  Eigen::Matrix4d m;
  for (std::size_t r = 0; r < 4; ++r) {
    const std::vector<double> row = numbers(node[r], where, 4);
    for (std::size_t c = 0; c < 4; ++c) m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c];
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) throw std::runtime_error(where + ": the last row must be 0 0 0 1");
  return m;
}

camera::Distortion distortion_of(const std::string& name, const std::string& where) {
  if (name == "radtan" || name == "radial-tangential" || name == "plumb_bob") return camera::Distortion::RadialTangential;
  if (name == "equidistant" || name == "fisheye") return camera::Distortion::Equidistant;
  if (name == "none") return camera::Distortion::None;
  throw std::runtime_error(where + ": distortion_model '" + name + "' is not radtan, equidistant or none");
}

camera::CameraModel camera_from_yaml(const YAML::Node& node, const std::string& name, const std::string& file) {
  const std::string where = file + ": " + name;
  camera::CameraModel m;
  m.name = name;
  const std::string model = node["camera_model"] ? node["camera_model"].as<std::string>() : std::string("pinhole");
  if (model != "pinhole") throw std::runtime_error(where + ": camera_model '" + model + "' is not pinhole");
  const std::vector<double> k = numbers(node["intrinsics"], where + ".intrinsics", 4);
  m.fx_px = k[0];
  m.fy_px = k[1];
  m.cx_px = k[2];
  m.cy_px = k[3];
  const YAML::Node resolution = node["resolution"];
  if (!resolution || !resolution.IsSequence() || resolution.size() != 2) {
    throw std::runtime_error(where + ".resolution: needs [width, height]");
  }
  m.width_px = io::parse_number<std::uint32_t>(where + ".resolution", resolution[0].Scalar(), {1U, 16384U});
  m.height_px = io::parse_number<std::uint32_t>(where + ".resolution", resolution[1].Scalar(), {1U, 16384U});
  m.distortion = distortion_of(node["distortion_model"] ? node["distortion_model"].as<std::string>() : "none", where);
  if (m.distortion != camera::Distortion::None) {
    const std::vector<double> d = numbers(node["distortion_coeffs"], where + ".distortion_coeffs", 4);
    std::copy(d.begin(), d.end(), m.coefficients.begin());
  }
  // Kalibr's T_cam_imu maps IMU-frame points into the camera: T_CB = T_BC^-1.
  Eigen::Isometry3d camera_from_body;
  camera_from_body.matrix() = matrix4(node["T_cam_imu"], where + ".T_cam_imu");
  const Eigen::Matrix3d r = camera_from_body.linear();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0) {
    throw std::runtime_error(where + ".T_cam_imu: the rotation part is not a rotation (R^T R = I, det R = 1)");
  }
  m.body_to_camera = camera_from_body.inverse();
  if (node["timeshift_cam_imu"]) {
    m.time_offset_s = io::parse_number<double>(where + ".timeshift_cam_imu", node["timeshift_cam_imu"].Scalar(), {-1.0, 1.0});
  }
  const std::string problem = camera::finish_model(m);
  if (!problem.empty()) throw std::runtime_error(where + ": " + problem);
  return m;
}

CameraRig read_camchain(const std::string& file) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    throw std::runtime_error("--camera '" + file + "' is not course, euroc or an existing camchain YAML file");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": not YAML: " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error(file + ": a Kalibr camchain has cam0, cam1, ... at the top");
  CameraRig rig;
  rig.intrinsics = true;
  rig.source = file;
  for (std::size_t i = 0; root["cam" + std::to_string(i)]; ++i) {
    const std::string name = "cam" + std::to_string(i);
    rig.cameras.push_back(camera_from_yaml(root[name], name, file));
  }
  if (rig.cameras.empty()) throw std::runtime_error(file + ": no cam0 (a Kalibr camchain has cam0, cam1, ...)");
  if (rig.cameras.size() != root.size()) throw std::runtime_error(file + ": keys other than cam0, cam1, ... in order");
  return rig;
}

}  // namespace

CameraRig load_camera_rig(const std::string& name, const Eigen::Isometry3d& pose_only_extrinsic) {
  if (name.empty()) {
    CameraRig rig;
    rig.cameras.emplace_back();
    rig.cameras.back().body_to_camera = pose_only_extrinsic;
    return rig;
  }
  const std::span<const camera::CameraModel> builtin = camera::find_camera_profile(name);
  if (!builtin.empty()) return {{builtin.begin(), builtin.end()}, true, name};
  return read_camchain(name);
}

}  // namespace vimu::host::dataset
