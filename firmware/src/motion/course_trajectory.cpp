#include "vimu/firmware/motion/course_trajectory.hpp"

#include "vimu/firmware/build_options.hpp"
#include "vimu/firmware/math/trig.hpp"
#include "vimu/firmware/motion/euler.hpp"
#include "vimu/firmware/motion/static_motion.hpp"

namespace vimu::firmware {
namespace {

constexpr Q62 kK = Q62::from_raw(static_cast<std::int64_t>(Int128{kPiQ60} * 4 / 10));  // pi / 10
constexpr Q62 kKSquared = multiply<62>(kK, kK);
constexpr Q32 kRollAmplitude = Q32::from_ratio(1, 10);
constexpr Q32 kPitchAmplitude = Q32::from_ratio(2, 10);
constexpr Q32 kOffset = Q32::from_int(5);

// c * value for a Q62 value and an integer c, into Q32.
constexpr Q32 times(std::int64_t c, Q62 value) { return Q32::from_raw(saturate64(round_shift(Int128{value.raw()} * c, 30))); }
// A binary angle of t / divisor turns (t in Q32 seconds).
template <std::uint64_t kDivisor>
constexpr BinaryAngle turns(Q32 t) {
  return {static_cast<std::uint32_t>(static_cast<std::uint64_t>(signed_divide_by<kDivisor>(t.raw())))};
}

}  // namespace

namespace {

// What the pose needs of the motion's angles.
struct CourseAngles {
  Q32 t;
  SinCos lap, fast;
  Q32 roll, pitch;
};

// The IMU's part of the truth: body rates and specific force. The motion and the pose are
// separate functions with their own stack frames, so neither's calls sit on the other's.
VIMU_OWN_FRAME CourseAngles measure(std::int64_t time_ns, TruthSample& truth) {
  CourseAngles angles;
  angles.t = seconds_from_ns(time_ns);
  angles.lap = sin_cos(turns<20>(angles.t));  // K t: one turn in 20 s
  angles.fast = sin_cos(turns<2>(angles.t));  // 10 K t
  const SinCos wobble = sin_cos(angle_from_radians(angles.t));
  const SinCos& lap = angles.lap;
  // p'' = (-15 K^2 cos Kt, -20 K^2 sin Kt, -100 K^2 sin 10Kt); specific force uses p'' - g.
  const std::array<Q32, 3> acceleration_minus_gravity = {-times(15, multiply_units(kKSquared, lap.cos)),
                                                         -times(20, multiply_units(kKSquared, lap.sin)),
                                                         -times(100, multiply_units(kKSquared, angles.fast.sin)) + kCourseGravity_m_s2};

  angles.roll = multiply<32>(kRollAmplitude, wobble.cos);
  angles.pitch = multiply<32>(kPitchAmplitude, wobble.sin);
  const Q32 roll_rate = -multiply<32>(kRollAmplitude, wobble.sin);
  const Q32 pitch_rate = multiply<32>(kPitchAmplitude, wobble.cos);
  // The yaw is the lap's angle K t: its sine and cosine are already there.
  const EulerZyx attitude =
      EulerZyx::from_sin_cos(sin_cos(angle_from_radians(angles.roll)), sin_cos(angle_from_radians(angles.pitch)), lap);
  truth.gyro_rad_s = attitude.body_rates(roll_rate, pitch_rate, kK.to<32>());
  truth.specific_force_m_s2 = attitude.world_to_body(acceleration_minus_gravity);
  return angles;
}

VIMU_OWN_FRAME void pose(const CourseAngles& angles, TruthSample& truth) {
  const SinCos &lap = angles.lap, &fast = angles.fast;
  truth.position_m = {times(15, lap.cos) + kOffset, times(20, lap.sin) + kOffset, fast.sin.to<32>() + kOffset};
  // p' = (-15 K sin Kt, 20 K cos Kt, 10 K cos 10Kt)
  truth.velocity_m_s = {-times(15, multiply_units(kK, lap.sin)), times(20, multiply_units(kK, lap.cos)),
                        times(10, multiply_units(kK, fast.cos))};
  truth.orientation_wxyz = quaternion_from_half_angles(angle_from_radians(Q32::from_raw(angles.roll.raw() / 2)),
                                                       angle_from_radians(Q32::from_raw(angles.pitch.raw() / 2)), turns<40>(angles.t));
}

}  // namespace

void CourseTrajectory::at(std::int64_t time_ns, bool with_pose, TruthSample& truth) const {
  truth = TruthSample{};
  truth.time_ns = time_ns;
  truth.has_pose = kTruthPose && with_pose;
  const CourseAngles angles = measure(time_ns, truth);
  if (kTruthPose && with_pose) pose(angles, truth);
}

}  // namespace vimu::firmware
