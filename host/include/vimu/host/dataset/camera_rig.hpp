#pragma once
// The cameras of a synthesized dataset: a built-in profile (course, euroc) or a Kalibr
// camchain YAML (camera_model pinhole; radtan, equidistant or none; intrinsics, resolution,
// T_cam_imu, timeshift_cam_imu). The files written beside a dataset are host/vio/vio_files.hpp's.
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/camera/camera_model.hpp"

namespace vimu::host::dataset {

struct CameraRig {
  std::vector<camera::CameraModel> cameras;
  bool intrinsics = false;  // false: camera poses only (no --camera)
  std::string source;       // the profile name or file
};

// --camera NAME|FILE; without it, one pose-only camera at `pose_only_extrinsic` (T_BC).
CameraRig load_camera_rig(const std::string& camera, const Eigen::Isometry3d& pose_only_extrinsic);

}  // namespace vimu::host::dataset
