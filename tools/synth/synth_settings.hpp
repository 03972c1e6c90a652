#pragma once
// vimu synth's settings (its command line) and what writing a dataset needs besides them.
#include <cstdint>
#include <string>
#include <vector>

#include "../io/bag_output.hpp"
#include "vimu/host/dataset/camera_rig.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/firmware/profiles.hpp"

namespace vimu::tools {

struct SynthSettings {
  std::string trajectory;
  std::string format = "auto";
  bool course = false;
  double duration_s = 20;  // --course only
  double knot_spacing_s = 0.05;
  double max_gap_s = 0.25;
  std::string profile{firmware::kDefaultProfileName};
  std::string profile_file;
  std::uint32_t rate_hz = 0;
  std::uint64_t seed = 1;
  bool noise_off = false;
  double gravity_m_s2 = 9.81;
  std::string output;
  bool force = false;  // replace an earlier dataset in --output
  double camera_rate_hz = 20;
  std::string camera_extrinsic;
  std::string camera;  // course | euroc | camchain YAML; empty: poses only
  bool features = false;
  std::string scene = "auto";  // house | room | auto (house with --course and no images, room otherwise)
  double pixel_noise_px = 0;
  bool images = false;
  double exposure_s = 0;
  double image_noise_levels = 0;
  BagOptions bag;  // also a ROS 2 bag
  std::string link;
  bool realtime = true;
  std::string compare_imu;
  std::vector<double> sweep_knot_spacing_s;
  std::string report_json;
  double still_start_s = -1;  // the rest before the motion; < 0: 2 s where cameras are written, else 0
  double ramp_s = 2;          // the ramp from rest into the motion
};

// The rest before the motion: --still-start, or when not given 2 s where cameras are written
// (a visual-inertial estimator initialises at rest) and none otherwise.
inline double still_start_seconds(const SynthSettings& s) {
  if (s.still_start_s >= 0) return s.still_start_s;
  return s.camera.empty() ? 0.0 : 2.0;
}

// What the dataset needs besides the settings.
struct DatasetRun {
  const firmware::ImuConfig& config;
  std::uint32_t rate_hz;
  std::uint64_t count;
  double world_gravity_m_s2;
  const host::dataset::CameraRig& rig;
  std::string profile_name;
};

}  // namespace vimu::tools
