#include "synth_cameras.hpp"

#include <algorithm>

#include <fmt/core.h>

namespace vimu::tools {
namespace {

// The landmarks the cameras see: the course's house, or a room around the motion.
host::camera::LandmarkWorld landmark_world(const SynthSettings& settings, const SynthMotion& motion) {
  const bool house = settings.scene == "house" || (settings.scene == "auto" && settings.course && !settings.images);
  if (house) return host::camera::house_world();
  Eigen::AlignedBox3d extent;
  double max_speed_m_s = 0;
  for (std::int64_t t = motion.start_ns;; t += 10'000'000) {
    const MotionState m = motion.source(std::min(t, motion.end_ns));
    extent.extend(m.position_m);
    max_speed_m_s = std::max(max_speed_m_s, m.velocity_m_s.norm());
    if (t >= motion.end_ns) break;
  }
  host::camera::RoomOptions options;
  options.seed = settings.seed;
  options.max_speed_m_s = max_speed_m_s;
  return host::camera::room_world(extent, options);
}

Eigen::Isometry3d body_pose_at(const SynthMotion& motion, std::int64_t time_ns) {
  const MotionState m = motion.source(std::clamp(time_ns, motion.start_ns, motion.end_ns));
  Eigen::Isometry3d world_body = Eigen::Isometry3d::Identity();
  world_body.linear() = m.orientation.toRotationMatrix();
  world_body.translation() = m.position_m;
  return world_body;
}

}  // namespace

void start_cameras(CameraSession& session, const SynthSettings& settings, const SynthMotion& motion, const DatasetRun& run,
                   const firmware::ImuEmulator& imu, const std::string& comment, host::logging::Ros2Bag* bag) {
  if (!(settings.camera_rate_hz > 0)) return;
  if (settings.features || settings.images) session.world = landmark_world(settings, motion);
  host::dataset::CameraOutputOptions options;
  options.rate_hz = settings.camera_rate_hz;
  options.features = settings.features;
  options.pixel_noise_px = settings.pixel_noise_px;
  options.seed = settings.seed;
  options.comment = comment;
  options.images = settings.images;
  options.exposure_s = settings.exposure_s;
  options.render.noise_sigma_levels = settings.image_noise_levels;
  if (bag != nullptr && settings.images) {
    for (const host::camera::CameraModel& m : run.rig.cameras)
      session.bag_topics.push_back(bag->image_topic("/" + m.name + "/image_raw", m.name));
    options.on_image = [bag, &session, &run](std::size_t camera, std::int64_t stamp_ns, std::span<const std::uint8_t> pixels) {
      const host::camera::CameraModel& m = run.rig.cameras[camera];
      bag->image(session.bag_topics[camera], stamp_ns, m.width_px, m.height_px, pixels);
    };
  }
  session.output.emplace(settings.output, run.rig, session.world ? &*session.world : nullptr, options);
  session.trigger.emplace(run.rig, motion.start_ns, motion.end_ns, settings.camera_rate_hz, static_cast<double>(run.rate_hz),
                          [&motion, &imu](std::uint64_t sample) { return motion.start_ns + imu.true_time_ns(sample); });
}

void advance_cameras(CameraSession& session, const SynthMotion& motion, std::int64_t time_ns) {
  if (!session.trigger) return;
  session.trigger->fire_until(time_ns, [&](std::int64_t trigger_ns) {
    session.output->frame(trigger_ns, [&motion](std::int64_t t) { return body_pose_at(motion, t); });
  });
}

void finish_cameras(CameraSession& session, const SynthSettings& settings, const host::dataset::CameraRig& rig,
                    nlohmann::ordered_json& report) {
  if (!session.output) return;
  session.output->close();
  report["camera_frames"] = session.output->frames();
  report["camera_trigger_divider"] = session.trigger->divider();
  report["cameras"] = rig.cameras.size();
  if (session.world) report["landmarks"] = session.world->landmarks.size();
  if (settings.features) report["observations"] = session.output->observations();
  if (settings.images) {
    report["images"] = session.output->images();
    nlohmann::ordered_json blank = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
      const std::uint64_t count = session.output->blank_images()[i];
      blank[rig.cameras[i].name] = count;
      if (count > 0) {
        fmt::print(stderr, "vimu synth: warning: {}: {} of {} images nearly blank (over half sky, or one flat grey level)\n",
                   rig.cameras[i].name, count, session.output->frames());
      }
    }
    report["blank_images"] = blank;
  }
}

}  // namespace vimu::tools
