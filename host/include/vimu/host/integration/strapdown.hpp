#pragma once
// Strapdown integration of body rate and specific force into orientation, velocity and
// position (world frame, gravity along -z by default), by Euler, midpoint or RK4 steps.
//
// Inputs come as a function of time (ImuSignal), so that the same integrators serve
// sampled data (SampledIntegrator) and continuous sources (spline trajectories, analytic
// test signals). With a continuous signal the steps are of order 1, 2 and 4. With sampled
// data Euler holds the step's first sample and midpoint takes the mean of its two samples
// (linear in between); RK4 reads the signal between samples from the quadratic through the
// previous, current and next samples (no look-ahead: the sample before the step is kept),
// since a linear reconstruction would cap it at second order in the sample spacing.
//
// Orientation is a unit quaternion (body to world), advanced by the SO(3) exponential of
// the rate over the step (Euler, midpoint) or integrated as q' = q (0, w) / 2 and
// renormalized (RK4). Time is int64 nanoseconds.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "vimu/host/geometry/so3.hpp"

namespace vimu::host::integration {

enum class Method : std::uint8_t { Euler, Midpoint, Rk4 };
const char* method_name(Method method);

struct NavState {
  std::int64_t time_ns = 0;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body to world
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

struct ImuValue {
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  // specific force, body frame
};

// The IMU signal at a time (seconds, double: steps are short and relative to the state).
using ImuSignal = std::function<ImuValue(double time_s)>;

using geometry::quaternion_exp;

// One step of `dt_s` from `state` (whose time is t_s in the signal's time base).
NavState step(Method method, const NavState& state, const ImuSignal& signal, double t_s, double dt_s, const Eigen::Vector3d& gravity_m_s2);

// Sampled data, integrated sample to sample.
struct ImuSampleInput {
  std::int64_t time_ns = 0;
  ImuValue value;
};

class SampledIntegrator {
 public:
  explicit SampledIntegrator(Method method, Eigen::Vector3d gravity_m_s2 = Eigen::Vector3d(0, 0, -9.81));
  // Starts from `initial` at its time; samples before it are ignored.
  void reset(const NavState& initial);
  // Integrates from the previous sample (or the initial state's time) to this one.
  const NavState& add(const ImuSampleInput& sample);
  const NavState& state() const { return state_; }
  Method method() const { return method_; }

 private:
  Method method_;
  Eigen::Vector3d gravity_;
  NavState state_;
  bool have_previous_ = false;
  bool have_before_previous_ = false;
  ImuSampleInput previous_;
  ImuSampleInput before_previous_;  // RK4: the sample before the step, for a quadratic
};

// Static alignment from samples of a sensor at rest: roll and pitch from the mean specific
// force (gravity), yaw 0, gyro bias = mean rate. Needs at least one sample.
struct StaticAlignment {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  double gravity_m_s2 = 0;  // |mean specific force|
};
StaticAlignment align_static(const std::vector<ImuValue>& samples);

}  // namespace vimu::host::integration
