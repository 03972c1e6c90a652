#pragma once
// The firmware's Q formats to and from double, for the tools (the firmware itself never
// sees a double).
#include <cmath>

#include "vimu/firmware/math/fixed_point.hpp"

namespace vimu::tools {

inline firmware::Q32 to_q32(double value) { return firmware::Q32::from_raw(std::llround(std::ldexp(value, 32))); }
inline double from_q32(firmware::Q32 value) { return std::ldexp(static_cast<double>(value.raw()), -32); }
inline double from_q62(firmware::Q62 value) { return std::ldexp(static_cast<double>(value.raw()), -62); }

}  // namespace vimu::tools
