#pragma once
// The camera side of a synthesized dataset: the scene the cameras see (synth --scene), the
// files (host/dataset/camera_output.hpp), the trigger at the IMU's samples and the bag's image topics.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vimu/host/dataset/camera_output.hpp"
#include "synth_motion.hpp"
#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/host/logging/ros2_bag.hpp"

namespace vimu::tools {

// The camera side of a dataset: the world it sees, its files, its trigger, its bag topics.
// Built in place (the output points at the world).
struct CameraSession {
  std::optional<host::camera::LandmarkWorld> world;
  std::optional<host::dataset::CameraOutput> output;
  std::optional<host::dataset::CameraTrigger> trigger;
  std::vector<std::uint16_t> bag_topics;
};

// Nothing without a camera rate; bag: also each image on /camN/image_raw (may be null).
void start_cameras(CameraSession& session, const SynthSettings& settings, const SynthMotion& motion, const DatasetRun& run,
                   const firmware::ImuEmulator& imu, const std::string& comment, host::logging::Ros2Bag* bag);
// Every frame triggered up to IMU time time_ns.
void advance_cameras(CameraSession& session, const SynthMotion& motion, std::int64_t time_ns);
// Closes the files; the counts into the report.
void finish_cameras(CameraSession& session, const SynthSettings& settings, const host::dataset::CameraRig& rig,
                    nlohmann::ordered_json& report);

}  // namespace vimu::tools
