#pragma once
// The firmware's Q formats to and from double, for the tools (the firmware itself never
// sees a double).
#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "vimu/firmware/math/fixed_point.hpp"
#include "vimu/firmware/motion/truth.hpp"

namespace vimu::tools {

inline firmware::Q32 to_q32(double value) { return firmware::Q32::from_raw(std::llround(std::ldexp(value, 32))); }
inline double from_q32(firmware::Q32 value) { return std::ldexp(static_cast<double>(value.raw()), -32); }
inline double from_q62(firmware::Q62 value) { return std::ldexp(static_cast<double>(value.raw()), -62); }

inline Eigen::Vector3d from_q32(const std::array<firmware::Q32, 3>& v) { return {from_q32(v[0]), from_q32(v[1]), from_q32(v[2])}; }

// A truth sample's pose (identity and zeros when it has none).
inline Eigen::Quaterniond truth_orientation(const firmware::TruthSample& t) {
  if (!t.has_pose) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(from_q62(t.orientation_wxyz[0]), from_q62(t.orientation_wxyz[1]), from_q62(t.orientation_wxyz[2]),
                            from_q62(t.orientation_wxyz[3]));
}

}  // namespace vimu::tools
