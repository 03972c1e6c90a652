#pragma once
// The VIO calibration files of a synthetic run (host/vio/vio_files.hpp makes their texts): the
// noise a device profile's configuration gives its data, and the folder of files.
#include <span>
#include <string>

#include "vimu/firmware/imu_emulator.hpp"
#include "vimu/host/camera/camera_model.hpp"
#include "vimu/host/vio/vio_files.hpp"

namespace vimu::tools {

// The true noise of data a device profile's configuration makes (synth, calibrate): N and K per
// axis (an axis without one: the sensor's largest), the bias terms a random walk does not hold
// named in the notes. noise_off: the data's only
// noise is the 32-bit output's rounding (full scale / 2^31 / sqrt(12 rate)), written as the
// density (a VIO needs a positive one), with no random walk but a floor at a millionth of it.
host::vio::ImuNoise profile_noise(const firmware::ImuConfig& config, bool noise_off);

using host::vio::write_vio_files;

}  // namespace vimu::tools
