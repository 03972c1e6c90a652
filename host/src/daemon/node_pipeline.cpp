#include "vimu/host/daemon/node_pipeline.hpp"

#include "vimu/host/motion/reference_imu.hpp"
#include "vimu/host/text/number_format.hpp"
#include "vimu/host/trajectory/euroc_format.hpp"

namespace vimu::host::daemon {

NodePipeline::NodePipeline(std::uint8_t node, const PipelineSettings& settings, Gravity gravity, NoiseMonitor::Quanta quanta,
                           double rate_hz)
    : node_(node),
      settings_(settings),
      gravity_(std::move(gravity)),
      checks_(settings.checks),
      noise_(quanta, rate_hz, settings.reference, settings.detect_still) {
  const std::string index = std::to_string(node);
  if (settings_.bag) {
    bag_imu_ = settings_.bag->imu_topic("/imu" + index, "imu" + index);
    bag_pose_ = settings_.bag->pose_topic("/imu" + index + "/pose", "world");
  }
  if (settings_.log_dir.empty()) return;
  imu_csv_ = std::make_unique<logging::DurableLog>(settings_.log_dir + "/imu" + index + ".csv", settings_.sync_interval_ns);
  imu_csv_->append(trajectory::kEurocImuHeader);
  trajectory_ = std::make_unique<logging::DurableLog>(settings_.log_dir + "/trajectory" + index + ".tum", settings_.sync_interval_ns);
  std::string header = "# timestamp tx ty tz qx qy qz qw (";
  header += integration::method_name(settings_.method);
  if (settings_.initial_state) {
    header += " from the initial state " + settings_.initial_state_source;
  } else {
    header += " from a static alignment over ";
    text::append_general(header, static_cast<double>(settings_.align_ns) * 1e-9, 6);
    header += " s";
  }
  header += "; gravity " + text::general(gravity_.m_s2, 9) + " m/s^2, " + gravity_.source + ")\n";
  trajectory_->append(header);
  if (!settings_.reference) return;
  truth_ = std::make_unique<logging::DurableLog>(settings_.log_dir + "/truth" + index + ".tum", settings_.sync_interval_ns);
  truth_->append(
      "# timestamp tx ty tz qx qy qz qw (the reference at each sample's sensor time, stamped with the sample's aligned "
      "host time: trajectory" +
      index + ".tum's time base)\n");
}

void NodePipeline::start_integration(const ImuSample& s) {
  const integration::ImuValue value{s.gyro_rad_s, s.accel_m_s2};
  integration::NavState initial;
  if (settings_.initial_state) {
    initial = *settings_.initial_state;
  } else {
    alignment_.push_back(value);
    if (s.host_time_ns - alignment_start_ns_ < settings_.align_ns) return;  // host time: continuous across restarts
    const integration::StaticAlignment a = integration::align_static(alignment_);
    gyro_bias_ = a.gyro_bias_rad_s;
    initial.orientation = a.orientation;
    if (gravity_.measure_at_alignment) {
      gravity_.m_s2 = a.gravity_m_s2;
      gravity_.source = "measured at alignment";
    }
    alignment_.clear();
  }
  initial.time_ns = s.host_time_ns;
  integrator_.emplace(settings_.method, Eigen::Vector3d(0, 0, -gravity_.m_s2));
  integrator_->reset(initial);
}

void NodePipeline::add(const ImuSample& s) {
  if (samples_ == 0) alignment_start_ns_ = s.host_time_ns;
  ++samples_;
  checks_.add(s);
  latency_.add(s.receive_time_ns - s.host_time_ns);
  if (imu_csv_) imu_csv_->append(trajectory::euroc_imu_line(s.host_time_ns, s.gyro_rad_s, s.accel_m_s2));
  if (settings_.bag) settings_.bag->imu(bag_imu_, s.host_time_ns, s.gyro_rad_s, s.accel_m_s2);
  noise_.add({s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z(), s.accel_m_s2.x(), s.accel_m_s2.y(), s.accel_m_s2.z()}, s.sensor_time_ns,
             s.epoch);
  if (truth_ && settings_.reference->covers(s.sensor_time_ns)) {
    const spline::PoseStamp pose = settings_.reference->pose(s.sensor_time_ns);
    truth_->append(trajectory::tum_line(s.host_time_ns, pose.position_m, pose.orientation));
  }
  if (!integrator_) {
    start_integration(s);
    return;
  }
  const integration::NavState& state = integrator_->add({s.host_time_ns, {s.gyro_rad_s - gyro_bias_, s.accel_m_s2}});
  if (trajectory_) trajectory_->append(trajectory::tum_line(state.time_ns, state.position_m, state.orientation));
  if (settings_.bag) settings_.bag->pose(bag_pose_, state.time_ns, state.position_m, state.orientation);
}

void NodePipeline::sync(std::int64_t now_ns, bool force) {
  for (auto* log : {&imu_csv_, &trajectory_, &truth_}) {
    if (*log) (*log)->sync(now_ns, force);
  }
}

void NodePipeline::close() {
  for (auto* log : {&imu_csv_, &trajectory_, &truth_}) {
    if (*log) (*log)->close();
  }
}

}  // namespace vimu::host::daemon
