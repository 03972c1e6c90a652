#include "vimu/firmware/motion/static_motion.hpp"

#include "vimu/firmware/motion/euler.hpp"

namespace vimu::firmware {

namespace {
// At rest p'' = 0, so the specific force is R^T (0, 0, g): "up" in the body frame. Its own frame
// (the rotation matrix) is gone before the quaternion's sines are computed.
VIMU_OWN_FRAME std::array<Q32, 3> gravity_in_body(StaticAttitude attitude, Q32 gravity_m_s2) {
  const EulerZyx rotation = EulerZyx::from_angles(angle_from_radians(attitude.roll_rad), angle_from_radians(attitude.pitch_rad),
                                                  angle_from_radians(attitude.yaw_rad));
  return rotation.world_to_body({Q32{}, Q32{}, gravity_m_s2});
}
}  // namespace

void StaticMotion::set(StaticAttitude attitude, Q32 gravity_m_s2) {
  sample_ = TruthSample{};
  sample_.specific_force_m_s2 = gravity_in_body(attitude, gravity_m_s2);
  sample_.has_pose = true;
  sample_.orientation_wxyz = quaternion_from_half_angles(angle_from_radians(Q32::from_raw(attitude.roll_rad.raw() / 2)),
                                                         angle_from_radians(Q32::from_raw(attitude.pitch_rad.raw() / 2)),
                                                         angle_from_radians(Q32::from_raw(attitude.yaw_rad.raw() / 2)));
}

}  // namespace vimu::firmware
