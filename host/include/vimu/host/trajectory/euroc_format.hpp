#pragma once
// The text formats vimu writes for trajectories and IMU data, in one place: EuRoC
// imu0/data.csv and state_groundtruth_estimate0/data.csv rows, TUM pose lines.
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

namespace vimu::host::trajectory {

inline constexpr const char* kEurocImuHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
    "a_RS_S_z [m s^-2]\n";
inline constexpr const char* kEurocStateHeader =
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], "
    "v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], "
    "b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n";
// A comment line in a state file that names the world's gravity (readers skip '#' lines).
inline constexpr const char* kGravityComment = "# gravity_m_s2: ";

// "t,wx,wy,wz,ax,ay,az\n": 12 significant digits (below one 32-bit LSB of any profile).
std::string euroc_imu_line(std::int64_t time_ns, const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2);

struct GroundTruthRow {
  std::int64_t time_ns = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_m_s2 = Eigen::Vector3d::Zero();
};
std::string euroc_state_line(const GroundTruthRow& row);

// "t x y z qx qy qz qw\n" with t in seconds (9 decimals), the rest 9 significant digits.
std::string tum_line(std::int64_t time_ns, const Eigen::Vector3d& position_m, const Eigen::Quaterniond& orientation);

}  // namespace vimu::host::trajectory
