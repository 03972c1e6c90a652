#pragma once
// How many of each repeatable error term one axis of the emulated IMU holds. The emulator
// (firmware) sizes its tables by these and every receiver-side reader of a device profile
// (host) refuses more: they live here because protocol is the one layer both depend on.
#include <cstddef>
#include <cstdint>

namespace vimu::protocol {

inline constexpr std::size_t kMaxGaussMarkovTerms = 6;
inline constexpr std::size_t kMaxSinusoids = 4;
inline constexpr std::size_t kMaxOscillations = 2;
inline constexpr std::uint8_t kMaxOutputFilterSamples = 4;  // the output's moving average, in samples

}  // namespace vimu::protocol
