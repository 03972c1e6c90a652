#include "vimu/host/dataset/camera_output.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <future>
#include <stdexcept>

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include "vimu/host/dataset/euroc_dataset.hpp"
#include "vimu/host/dataset/png_file.hpp"

namespace vimu::host::dataset {
namespace {

namespace camera = host::camera;
namespace fs = std::filesystem;

std::string camera_sensor_yaml(const std::string& comment, double rate_hz, const camera::CameraModel& m, bool intrinsics) {
  YAML::Emitter out;
  out << YAML::Comment(intrinsics ? "Camera sensor yaml (EuRoC keys)" : "Camera extrinsics and rate (poses only: no --camera)")
      << YAML::Newline << YAML::BeginMap;
  emit_sensor_head(out, "camera", comment, m.body_to_camera, rate_hz);
  if (intrinsics) {
    out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << YAML::BeginSeq << m.width_px << m.height_px << YAML::EndSeq;
    out << YAML::Key << "camera_model" << YAML::Value << "pinhole";
    out << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow << YAML::BeginSeq << yaml_number(m.fx_px) << yaml_number(m.fy_px)
        << yaml_number(m.cx_px) << yaml_number(m.cy_px) << YAML::EndSeq << YAML::Comment("fu, fv, cu, cv");
    out << YAML::Key << "distortion_model" << YAML::Value << std::string(camera::distortion_name(m.distortion));
    out << YAML::Key << "distortion_coefficients" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const double k : m.coefficients) out << yaml_number(k);
    out << YAML::EndSeq;
    out << YAML::Key << "timeshift_cam_imu" << YAML::Value << yaml_number(m.time_offset_s) << YAML::Comment("s: t_imu = t_cam + this");
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// Kalibr: t_imu = t_cam + timeshift, so a camera stamps the trigger at IMU time t as t - shift.
std::int64_t time_offset_ns(const camera::CameraModel& m) { return static_cast<std::int64_t>(std::llround(m.time_offset_s * 1e9)); }

std::string image_name(std::int64_t stamp_ns) { return fmt::format("{}.png", stamp_ns); }

// The world the cameras see: landmarks.csv and patches.csv; with the features also the course
// simulator's all_points.txt and its keyframe/ folder.
void write_world(const std::string& root, const camera::LandmarkWorld& world, bool course_layout) {
  std::error_code error;
  io::LineFile landmarks((fs::path(root) / "landmarks.csv").string());
  landmarks.write("#landmark_id,x [m],y [m],z [m],patch\n");
  std::string points;
  for (const camera::Landmark& l : world.landmarks) {
    const Eigen::Vector3d& p = l.position_m;
    landmarks.write(fmt::format("{},{:.17g},{:.17g},{:.17g},{}\n", l.id, p.x(), p.y(), p.z(), l.patch));
    points += fmt::format("{:.17g} {:.17g} {:.17g} 1\n", p.x(), p.y(), p.z());
  }
  landmarks.close();
  io::LineFile patches((fs::path(root) / "patches.csv").string());
  patches.write(fmt::format("#texture_cell_m {}\n", world.texture_cell_m));
  patches.write("#patch,origin x,y,z [m],edge_a x,y,z [m],edge_b x,y,z [m] (a rectangle, front along edge_a x edge_b)\n");
  for (std::size_t i = 0; i < world.patches.size(); ++i) {
    const camera::PlanarPatch& q = world.patches[i];
    patches.write(fmt::format("{},{},{},{},{},{},{},{},{},{}\n", i, q.origin_m.x(), q.origin_m.y(), q.origin_m.z(), q.edge_a_m.x(),
                              q.edge_a_m.y(), q.edge_a_m.z(), q.edge_b_m.x(), q.edge_b_m.y(), q.edge_b_m.z()));
  }
  patches.close();
  if (!course_layout) return;
  io::write_whole_file((fs::path(root) / "all_points.txt").string(), points);
  fs::create_directories(fs::path(root) / "keyframe", error);
  if (error) throw std::runtime_error("cannot create " + (fs::path(root) / "keyframe").string() + ": " + error.message());
}

std::string tum_time(std::int64_t ns) {
  return fmt::format("{}{}.{:09d}", ns < 0 ? "-" : "", std::llabs(ns) / 1000000000, std::llabs(ns) % 1000000000);
}

}  // namespace

CameraOutput::CameraOutput(const std::string& root, const CameraRig& rig, const camera::LandmarkWorld* world,
                           const CameraOutputOptions& options)
    : root_(root), rig_(rig), world_(world), options_(options), random_(options.seed ^ 0xC0FFEEULL) {
  if ((options_.features || options_.images) && (!rig_.intrinsics || world_ == nullptr)) {
    throw std::logic_error("camera features and images need intrinsics and a landmark world");
  }
  if (options_.images && !(world_->texture_cell_m > 0)) {
    throw std::runtime_error("--images needs textured surfaces: --scene room (the house is points and lines only)");
  }
  const fs::path mav = fs::path(root) / "mav0";
  poses_.resize(rig_.cameras.size());
  blank_images_.assign(rig_.cameras.size(), 0);
  observation_files_.resize(rig_.cameras.size());
  image_lists_.resize(rig_.cameras.size());
  std::error_code error;
  for (std::size_t i = 0; i < rig_.cameras.size(); ++i) {
    const camera::CameraModel& m = rig_.cameras[i];
    const fs::path folder = mav / m.name;
    fs::create_directories(folder, error);
    if (error) throw std::runtime_error("cannot create " + folder.string() + ": " + error.message());
    poses_[i].open((folder / "data_tum.txt").string());
    poses_[i].write("# camera poses T_WC (TUM: t[s] tx ty tz qx qy qz qw), T_WC = T_WB T_BC, t = the camera's stamp\n");
    io::write_whole_file((folder / "sensor.yaml").string(), camera_sensor_yaml(options_.comment, options_.rate_hz, m, rig_.intrinsics));
    if (options_.features) {
      observation_files_[i].open((folder / "observations.csv").string());
      observation_files_[i].write("#timestamp [ns],landmark_id,u [px],v [px]\n");
    }
    if (options_.images) {
      fs::create_directories(folder / "data", error);
      if (error) throw std::runtime_error("cannot create " + (folder / "data").string() + ": " + error.message());
      image_lists_[i].open((folder / "data.csv").string());
      image_lists_[i].write("#timestamp [ns],filename\n");
      renderers_.push_back(std::make_unique<camera::ImageRenderer>(m, *world_, options_.render));
      images_of_.emplace_back(static_cast<std::size_t>(m.width_px) * m.height_px);
      image_random_.emplace_back(options_.seed * 0x9E3779B97F4A7C15ULL + i + 1);
    }
  }
  if (options_.features || options_.images) write_world(root, *world_, options_.features);
}

void CameraOutput::frame(std::int64_t trigger_ns, const BodyPose& body_pose) {
  const Eigen::Isometry3d world_body = body_pose(trigger_ns);
  std::vector<std::int64_t> stamps_ns;
  for (const camera::CameraModel& m : rig_.cameras) stamps_ns.push_back(trigger_ns - time_offset_ns(m));
  if (options_.images) {
    std::vector<std::future<void>> rendering;
    for (std::size_t i = 1; i < rig_.cameras.size(); ++i) {
      rendering.push_back(std::async(std::launch::async, [this, i, trigger_ns, &stamps_ns, &world_body, &body_pose] {
        write_image(i, trigger_ns, stamps_ns[i], world_body, body_pose);
      }));
    }
    write_image(0, trigger_ns, stamps_ns[0], world_body, body_pose);
    for (std::future<void>& f : rendering) f.get();  // rethrows a failed write
    if (options_.on_image) {
      for (std::size_t i = 0; i < rig_.cameras.size(); ++i) options_.on_image(i, stamps_ns[i], images_of_[i]);
    }
  }
  for (std::size_t i = 0; i < rig_.cameras.size(); ++i) {
    const camera::CameraModel& m = rig_.cameras[i];
    const std::int64_t stamp_ns = stamps_ns[i];
    const Eigen::Isometry3d world_camera = world_body * m.body_to_camera;
    const Eigen::Quaterniond q(world_camera.linear());
    const Eigen::Vector3d& t = world_camera.translation();
    poses_[i].write(fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", tum_time(stamp_ns), t.x(), t.y(), t.z(),
                                q.x(), q.y(), q.z(), q.w()));
    if (options_.features) write_features(i, stamp_ns, world_camera);
    if (options_.images) {
      image_lists_[i].write(fmt::format("{},{}\n", stamp_ns, image_name(stamp_ns)));
      ++images_;
    }
  }
  ++frames_;
}

void CameraOutput::write_image(std::size_t index, std::int64_t trigger_ns, std::int64_t stamp_ns, const Eigen::Isometry3d& world_body,
                               const BodyPose& body_pose) {
  const camera::CameraModel& m = rig_.cameras[index];
  // Motion blur: poses spread evenly over the exposure, centred on the trigger, one per 2.5 ms
  // (2 to 16: a render each).
  std::vector<Eigen::Isometry3d> poses;
  const int count = options_.exposure_s > 0 ? std::clamp(static_cast<int>(std::ceil(options_.exposure_s / 2.5e-3)), 2, 16) : 1;
  for (int k = 0; k < count; ++k) {
    const double offset_s = count == 1 ? 0.0 : (static_cast<double>(k) / (count - 1) - 0.5) * options_.exposure_s;
    const std::int64_t t = trigger_ns + static_cast<std::int64_t>(std::llround(offset_s * 1e9));
    poses.push_back(((count == 1 ? world_body : body_pose(t)) * m.body_to_camera).inverse());
  }
  std::vector<std::uint8_t>& image = images_of_[index];
  renderers_[index]->render(poses, image, image_random_[index]);
  if (camera::nearly_blank(image, renderers_[index]->sky_share())) ++blank_images_[index];
  write_gray_png((fs::path(root_) / "mav0" / m.name / "data" / image_name(stamp_ns)).string(), image, m.width_px, m.height_px);
}

void CameraOutput::write_features(std::size_t index, std::int64_t stamp_ns, const Eigen::Isometry3d& world_camera) {
  const camera::CameraModel& m = rig_.cameras[index];
  const Eigen::Isometry3d camera_world = world_camera.inverse();
  std::vector<camera::Observation> seen = camera::observe(m, *world_, camera_world, options_.rules);
  camera::add_pixel_noise(seen, options_.pixel_noise_px, random_);
  std::string rows;
  for (const camera::Observation& o : seen)
    rows += fmt::format("{},{},{:.17g},{:.17g}\n", stamp_ns, o.landmark_id, o.pixel.x(), o.pixel.y());
  observation_files_[index].write(rows);
  observations_ += seen.size();
  if (index != 0) return;
  const fs::path keyframe = fs::path(root_) / "keyframe";
  std::string points;
  for (const camera::Observation& o : seen) {
    const Eigen::Vector3d& p = world_->landmarks[o.landmark_id].position_m;
    points += fmt::format("{:.17g} {:.17g} {:.17g} 1 {:.17g} {:.17g}\n", p.x(), p.y(), p.z(), o.normalized.x(), o.normalized.y());
  }
  io::write_whole_file((keyframe / fmt::format("all_points_{}.txt", frames_)).string(), points);
  // Segments with both ends in front of the camera (the course simulator's rule for lines).
  std::string lines;
  for (const camera::Segment& s : world_->segments) {
    const Eigen::Vector3d a = camera_world * world_->landmarks[s.first].position_m;
    const Eigen::Vector3d b = camera_world * world_->landmarks[s.second].position_m;
    if (!(a.z() > 0) || !(b.z() > 0)) continue;
    lines += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", a.x() / a.z(), a.y() / a.z(), b.x() / b.z(), b.y() / b.z());
  }
  io::write_whole_file((keyframe / fmt::format("all_lines_{}.txt", frames_)).string(), lines);
}

CameraTrigger::CameraTrigger(const CameraRig& rig, std::int64_t start_ns, std::int64_t end_ns, double rate_hz, double imu_rate_hz,
                             SampleTime sample_time_ns)
    : first_ns_(start_ns), end_ns_(end_ns), rate_hz_(rate_hz), sample_time_ns_(std::move(sample_time_ns)) {
  for (const camera::CameraModel& m : rig.cameras) first_ns_ = std::max(first_ns_, start_ns + time_offset_ns(m));
  const double ratio = imu_rate_hz / rate_hz;
  // Locked only while a divider's samples are countable (a rate of 1e-300 Hz is one frame, not
  // a divider of 2e302 that overflows).
  if (sample_time_ns_ && ratio >= 1 && ratio <= 1e9 && std::fabs(ratio - std::round(ratio)) < 1e-9) {
    divider_ = static_cast<std::uint64_t>(std::llround(ratio));
  }
}

std::int64_t CameraTrigger::next() const {
  if (divider_ > 0) return sample_time_ns_(index_ * divider_);
  // Not locked to the samples: every 1 / rate from the first instant no camera stamps too early;
  // past the end (or beyond int64) the trigger is done.
  const double t_ns = static_cast<double>(first_ns_) + static_cast<double>(index_) * 1e9 / rate_hz_;
  if (!(t_ns <= static_cast<double>(end_ns_))) return std::numeric_limits<std::int64_t>::max();
  return first_ns_ + static_cast<std::int64_t>(std::llround(static_cast<double>(index_) * 1e9 / rate_hz_));
}

void CameraOutput::close() {
  for (io::LineFile& f : poses_) f.close();
  for (std::vector<io::LineFile>* files : {&observation_files_, &image_lists_}) {
    for (io::LineFile& f : *files) {
      if (f.is_open()) f.close();
    }
  }
}

}  // namespace vimu::host::dataset
