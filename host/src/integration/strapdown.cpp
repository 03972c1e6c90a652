#include "vimu/host/integration/strapdown.hpp"

#include <cmath>
#include <stdexcept>

namespace vimu::host::integration {
namespace {

// d/dt of (q, v, p) for body rate w and specific force f at orientation q.
struct Derivative {
  Eigen::Vector4d q;  // w, x, y, z
  Eigen::Vector3d v, p;
};

Eigen::Vector4d coefficients(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Quaterniond from_coefficients(const Eigen::Vector4d& c) { return Eigen::Quaterniond(c(0), c(1), c(2), c(3)); }

Derivative derivative(const Eigen::Vector4d& q_coefficients, const Eigen::Vector3d& v, const ImuValue& imu,
                      const Eigen::Vector3d& gravity) {
  const Eigen::Quaterniond q = from_coefficients(q_coefficients);
  const Eigen::Quaterniond rate(0, imu.gyro_rad_s.x(), imu.gyro_rad_s.y(), imu.gyro_rad_s.z());
  const Eigen::Quaterniond q_dot = q * rate;
  Derivative d;
  d.q = 0.5 * coefficients(q_dot);
  // The unnormalized quaternion still rotates correctly once scaled back to unit length.
  d.v = q.normalized() * imu.accel_m_s2 + gravity;
  d.p = v;
  return d;
}

}  // namespace

const char* method_name(Method method) {
  switch (method) {
    case Method::Euler:
      return "euler";
    case Method::Midpoint:
      return "midpoint";
    case Method::Rk4:
      return "rk4";
  }
  return "?";
}

NavState step(Method method, const NavState& state, const ImuSignal& signal, double t, double dt, const Eigen::Vector3d& gravity) {
  NavState next = state;
  next.time_ns = state.time_ns + static_cast<std::int64_t>(std::llround(dt * 1e9));
  switch (method) {
    case Method::Euler: {
      // The rates at the start of the step, held over it.
      const ImuValue a = signal(t);
      const Eigen::Vector3d accel_world = state.orientation * a.accel_m_s2 + gravity;
      next.position_m = state.position_m + state.velocity_m_s * dt + 0.5 * accel_world * dt * dt;
      next.velocity_m_s = state.velocity_m_s + accel_world * dt;
      next.orientation = (state.orientation * quaternion_exp(a.gyro_rad_s * dt)).normalized();
      break;
    }
    case Method::Midpoint: {
      // Rates at the middle of the step; the force rotated at the middle orientation.
      const ImuValue m = signal(t + 0.5 * dt);
      const Eigen::Quaterniond q_middle = state.orientation * quaternion_exp(m.gyro_rad_s * (0.5 * dt));
      next.orientation = (state.orientation * quaternion_exp(m.gyro_rad_s * dt)).normalized();
      const Eigen::Vector3d accel_world = q_middle * m.accel_m_s2 + gravity;
      next.position_m = state.position_m + state.velocity_m_s * dt + 0.5 * accel_world * dt * dt;
      next.velocity_m_s = state.velocity_m_s + accel_world * dt;
      break;
    }
    case Method::Rk4: {
      const ImuValue start = signal(t), middle = signal(t + 0.5 * dt), end = signal(t + dt);
      const Eigen::Vector4d q0 = coefficients(state.orientation);
      const Eigen::Vector3d& v0 = state.velocity_m_s;
      const Eigen::Vector3d& p0 = state.position_m;
      const Derivative k1 = derivative(q0, v0, start, gravity);
      const Derivative k2 = derivative(q0 + 0.5 * dt * k1.q, v0 + 0.5 * dt * k1.v, middle, gravity);
      const Derivative k3 = derivative(q0 + 0.5 * dt * k2.q, v0 + 0.5 * dt * k2.v, middle, gravity);
      const Derivative k4 = derivative(q0 + dt * k3.q, v0 + dt * k3.v, end, gravity);
      next.orientation = from_coefficients(q0 + dt / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q)).normalized();
      next.velocity_m_s = v0 + dt / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
      next.position_m = p0 + dt / 6 * (k1.p + 2 * k2.p + 2 * k3.p + k4.p);
      break;
    }
  }
  return next;
}

SampledIntegrator::SampledIntegrator(Method method, Eigen::Vector3d gravity) : method_(method), gravity_(gravity) {}

void SampledIntegrator::reset(const NavState& initial) {
  state_ = initial;
  have_previous_ = false;
  have_before_previous_ = false;
}

const NavState& SampledIntegrator::add(const ImuSampleInput& sample) {
  if (sample.time_ns < state_.time_ns) return state_;
  if (!have_previous_) {
    // The first sample: hold it back to the initial state's time.
    previous_ = sample;
    previous_.time_ns = state_.time_ns;
    have_previous_ = true;
  }
  const double dt = static_cast<double>(sample.time_ns - previous_.time_ns) * 1e-9;
  if (dt > 0) {
    const ImuSampleInput a = previous_, b = sample;
    const std::int64_t end = sample.time_ns;
    if (method_ == Method::Rk4 && have_before_previous_) {
      // Lagrange quadratic through (-h, z), (0, a), (dt, b), read at t in [0, dt].
      const ImuSampleInput z = before_previous_;
      const double h = static_cast<double>(previous_.time_ns - z.time_ns) * 1e-9;
      const ImuSignal quadratic = [&z, &a, &b, dt, h](double t) {
        const double wz = t * (t - dt) / (h * (h + dt));
        const double wa = (t + h) * (t - dt) / (-h * dt);
        const double wb = (t + h) * t / ((dt + h) * dt);
        return ImuValue{wz * z.value.gyro_rad_s + wa * a.value.gyro_rad_s + wb * b.value.gyro_rad_s,
                        wz * z.value.accel_m_s2 + wa * a.value.accel_m_s2 + wb * b.value.accel_m_s2};
      };
      state_ = step(method_, state_, quadratic, 0.0, dt, gravity_);
    } else {
      // Piecewise linear between the two samples, time relative to the step's start.
      const ImuSignal linear = [&a, &b, dt](double t) {
        const double w = t / dt;
        return ImuValue{(1 - w) * a.value.gyro_rad_s + w * b.value.gyro_rad_s, (1 - w) * a.value.accel_m_s2 + w * b.value.accel_m_s2};
      };
      state_ = step(method_, state_, linear, 0.0, dt, gravity_);
    }
    state_.time_ns = end;
    before_previous_ = previous_;
    have_before_previous_ = true;
  }
  previous_ = sample;
  return state_;
}

StaticAlignment align_static(const std::vector<ImuValue>& samples) {
  if (samples.empty()) throw std::invalid_argument("static alignment needs at least one sample");
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), rate = Eigen::Vector3d::Zero();
  for (const ImuValue& s : samples) force += s.accel_m_s2, rate += s.gyro_rad_s;
  force /= static_cast<double>(samples.size());
  rate /= static_cast<double>(samples.size());
  StaticAlignment a;
  a.gyro_bias_rad_s = rate;
  a.gravity_m_s2 = force.norm();
  // At rest the specific force is R^T (0, 0, g): roll and pitch follow, yaw is unobservable.
  const double roll = std::atan2(force.y(), force.z());
  const double pitch = std::atan2(-force.x(), std::hypot(force.y(), force.z()));
  a.orientation = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  // (yaw 0: R = Rz(0) Ry(pitch) Rx(roll))
  return a;
}

}  // namespace vimu::host::integration
