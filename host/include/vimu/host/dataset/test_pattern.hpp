#pragma once
// A deterministic test pattern of samples (sinusoids, ramps, saturated and extreme values,
// every status bit), for exercising decoders and third-party tools without the emulator.
#include <cstdint>

#include "vimu/protocol/sample.hpp"

namespace vimu::host::dataset {

protocol::SampleRecord test_pattern_sample(std::uint64_t index, std::uint32_t rate_hz);

}  // namespace vimu::host::dataset
